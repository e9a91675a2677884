//! FMU states: a deep copy of an instance's simulation state (fmi2GetFMUstate) and its
//! serialized form (fmi2SerializeFMUstate).
//!
//! Byte layout, little-endian:
//! `MAGIC` | format version u32 | GUID (u32 length, UTF-8) | state u8 | time f64 |
//! last successful time f64 | n u32 + n f64 (settable Reals, table order) |
//! n u32 + n i32 (settable Integers) | n u32 + n u8 (settable Booleans) |
//! n u32 + n f64 (the model's internal state) | CRC-32 of all bytes before it, u32.

use crate::description::guid;
use crate::instance::Instance;
use crate::model::{Access, Model};
use crate::state::State;

/// The first bytes of every serialized state of this layer.
pub const MAGIC: &[u8; 8] = b"FMI2XST\x01";
/// The version of the byte layout; a state of another version is refused.
pub const FORMAT_VERSION: u32 = 1;

/// A saved simulation state of one instance.
#[derive(Clone)]
pub struct Snapshot<M> {
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) last_successful_time: f64,
    pub(crate) model: M,
}

impl<M: Model> Snapshot<M> {
    /// The simulation state of `inst`.
    pub fn of(inst: &Instance<M>) -> Self {
        Snapshot {
            state: inst.state,
            time: inst.time,
            last_successful_time: inst.last_successful_time,
            model: inst.model.clone(),
        }
    }

    /// The serialized bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(512);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        let g = guid::<M>();
        out.extend_from_slice(&(g.len() as u32).to_le_bytes());
        out.extend_from_slice(g.as_bytes());
        out.push(self.state.index());
        out.extend_from_slice(&self.time.to_le_bytes());
        out.extend_from_slice(&self.last_successful_time.to_le_bytes());
        let (mut reals, mut ints, mut bools) = (Vec::new(), Vec::new(), Vec::new());
        for v in M::variables() {
            match v.access {
                Access::Real { get, set: Some(_) } => reals.push(get(&self.model)),
                Access::Integer { get, set: Some(_) } => ints.push(get(&self.model)),
                Access::Boolean { get, set: Some(_) } => bools.push(get(&self.model) as u8),
                _ => {}
            }
        }
        let mut internal = Vec::new();
        self.model.save_internal(&mut internal);
        put_f64s(&mut out, &reals);
        out.extend_from_slice(&(ints.len() as u32).to_le_bytes());
        for i in ints {
            out.extend_from_slice(&i.to_le_bytes());
        }
        out.extend_from_slice(&(bools.len() as u32).to_le_bytes());
        out.extend_from_slice(&bools);
        put_f64s(&mut out, &internal);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Reads serialized bytes; any truncation, corruption, foreign origin or value the model
    /// refuses is an error, and nothing is half-restored.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < MAGIC.len() + 8 {
            return Err(format!(
                "{} bytes are too few to be a serialized FMU state",
                bytes.len()
            ));
        }
        if &bytes[..MAGIC.len()] != MAGIC {
            return Err(
                "the bytes are not a serialized FMU state of this FMU (wrong magic)".into(),
            );
        }
        let (body, crc) = bytes.split_at(bytes.len() - 4);
        let crc = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
        let mut r = Cursor {
            bytes: body,
            at: MAGIC.len(),
        };
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized state has format version {version}; this FMU reads version {FORMAT_VERSION}"
            ));
        }
        if crc32fast::hash(body) != crc {
            return Err("serialized state is corrupted or truncated (checksum mismatch)".into());
        }
        let n = r.u32()? as usize;
        let g = String::from_utf8_lossy(r.take(n)?).into_owned();
        let ours = guid::<M>();
        if g != ours {
            return Err(format!(
                "serialized state belongs to an FMU with GUID {g}, not this one ({ours})"
            ));
        }
        let state = State::from_index(r.u8()?).ok_or("serialized state has an unknown state")?;
        // What fmi2GetFMUstate can have saved: never Fatal, and never StepCanceled, since
        // steps here are synchronous.
        if matches!(state, State::Fatal | State::StepCanceled) {
            return Err(format!(
                "serialized state is in state {state:?}, which no FMU state of this FMU can have"
            ));
        }
        let time = r.f64()?;
        let last_successful_time = r.f64()?;
        let reals = r.f64s()?;
        let n = r.u32()? as usize;
        let ints = (0..n).map(|_| r.i32()).collect::<Result<Vec<_>, _>>()?;
        let n = r.u32()? as usize;
        let bools = r.take(n)?.to_vec();
        let internal = r.f64s()?;
        if r.at != body.len() {
            return Err("serialized state has trailing bytes".into());
        }
        let mut model = M::default();
        let (mut ri, mut ii, mut bi) = (reals.iter(), ints.iter(), bools.iter());
        let count = "serialized state does not match this FMU's variables";
        for v in M::variables() {
            match v.access {
                Access::Real { set: Some(set), .. } => {
                    let x = *ri.next().ok_or(count)?;
                    if !v.admits(x) {
                        return Err(format!(
                            "serialized state has {} = {x}, outside {}",
                            v.name,
                            v.range_text()
                        ));
                    }
                    set(&mut model, x)
                }
                Access::Integer { set: Some(set), .. } => {
                    let i = *ii.next().ok_or(count)?;
                    if !v.admits(i as f64) {
                        return Err(format!(
                            "serialized state has {} = {i}, outside {}",
                            v.name,
                            v.range_text()
                        ));
                    }
                    set(&mut model, i)
                }
                Access::Boolean { set: Some(set), .. } => {
                    set(&mut model, *bi.next().ok_or(count)? != 0)
                }
                _ => {}
            }
        }
        if ri.next().is_some() || ii.next().is_some() || bi.next().is_some() {
            return Err(count.into());
        }
        if !time.is_finite() || !last_successful_time.is_finite() {
            return Err("serialized state has a non-finite time".into());
        }
        model.load_internal(&internal).map_err(|e| e.0)?;
        model.update().map_err(|e| e.0)?;
        for v in M::variables() {
            if let Access::Real { get, .. } = v.access {
                let x = get(&model);
                if !x.is_finite() {
                    return Err(format!(
                        "serialized state gives {} = {x}: its parameters and state do not go together",
                        v.name
                    ));
                }
            }
        }
        Ok(Snapshot {
            state,
            time,
            last_successful_time,
            model,
        })
    }
}

fn put_f64s(out: &mut Vec<u8>, xs: &[f64]) {
    out.extend_from_slice(&(xs.len() as u32).to_le_bytes());
    for x in xs {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or("serialized state is truncated")?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
    fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.u32()? as usize;
        if n > self.bytes.len() / 8 {
            return Err("serialized state is truncated".into());
        }
        (0..n).map(|_| self.f64()).collect()
    }
}
