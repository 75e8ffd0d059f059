//! Bodies of the FMU-state functions, shared by FMI 2 and FMI 3 (which differ only in the
//! exported names): get/set/free a [`Snapshot`] behind an opaque pointer, and its serialized size
//! and bytes. `name` is the calling function's name for messages.

use crate::instance::{slice_mut, Instance};
use crate::logging::Status;
use crate::snapshot::Snapshot;
use std::ffi::c_void;

/// Stores the instance's state in `*slot`, allocating a snapshot when `*slot` is NULL.
pub(crate) unsafe fn get(inst: &mut Instance, name: &str, slot: *mut *mut c_void) -> Result<Status, String> {
    let slot = slot
        .as_mut()
        .ok_or_else(|| format!("{name}: FMU state pointer is NULL"))?;
    let snap = inst.snapshot();
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(snap)) as *mut c_void;
    } else {
        *(*slot as *mut Snapshot) = snap;
    }
    Ok(Status::Ok)
}

unsafe fn snapshot<'a>(name: &str, state: *mut c_void) -> Result<&'a Snapshot, String> {
    (state as *const Snapshot)
        .as_ref()
        .ok_or_else(|| format!("{name}: FMU state is NULL"))
}

/// Restores the instance from the snapshot `state`.
pub(crate) unsafe fn set(inst: &mut Instance, name: &str, state: *mut c_void) -> Result<Status, String> {
    inst.restore(snapshot(name, state)?)
}

/// Frees the snapshot in `*slot` (if any) and sets `*slot` to NULL.
pub(crate) unsafe fn free(slot: *mut *mut c_void) -> Result<Status, String> {
    if let Some(slot) = slot.as_mut() {
        if !slot.is_null() {
            drop(Box::from_raw(*slot as *mut Snapshot));
            *slot = std::ptr::null_mut();
        }
    }
    Ok(Status::Ok)
}

/// Writes the serialized size of `state` to `*size`.
pub(crate) unsafe fn serialized_size(
    name: &str,
    state: *mut c_void,
    size: *mut usize,
) -> Result<Status, String> {
    let snap = snapshot(name, state)?;
    *size.as_mut().ok_or_else(|| format!("{name}: size is NULL"))? = snap.to_bytes().len();
    Ok(Status::Ok)
}

/// Serializes `state` into `bytes` (exactly `size` bytes).
pub(crate) unsafe fn serialize(
    name: &str,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Result<Status, String> {
    let data = snapshot(name, state)?.to_bytes();
    if size != data.len() {
        return Err(format!(
            "{name}: size = {size}, but the state needs {} bytes",
            data.len()
        ));
    }
    slice_mut(bytes, size, "serializedState")?.copy_from_slice(&data);
    Ok(Status::Ok)
}
