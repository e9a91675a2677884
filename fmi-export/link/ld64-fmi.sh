#!/bin/sh
# The linker of the darwin FMUs (see .cargo/config.toml): LLVM's ld64, i.e. rust-lld, which rustc
# puts on PATH. rustc's list of exported symbols also names the #[no_mangle] helper callback_log
# of fmi-sys, and ld64 takes no second list to hide it, so the list is cut to the fmi2* and fmi3*
# functions here. The install name is the library's file name, not the build folder.
set -eu
prev=
out=
for arg in "$@"; do
    case $prev in
    -exported_symbols_list)
        grep '^_fmi[23]' "$arg" >"$arg.fmi"
        mv "$arg.fmi" "$arg"
        ;;
    -o) out=$arg ;;
    esac
    prev=$arg
done
exec rust-lld "$@" -install_name "@rpath/${out##*/}"
