/* Wine 8 lacks bcryptprimitives.dll, whose ProcessPrng Rust's standard library (1.78 and later)
 * imports; Windows 10 and later have it. For the Wine test only, this stub forwards it to
 * advapi32's RtlGenRandom (SystemFunction036). It is never packed into an FMU. */
#include <windows.h>
BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);
__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG n = length > 0x7fffffff ? 0x7fffffff : (ULONG)length;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        length -= n;
    }
    return TRUE;
}
