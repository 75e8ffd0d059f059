//! Where the resources are: FMI 2 resource URIs, FMI 3 resource paths, and the fallback next to
//! the library itself (`binaries/<platform>/WheelRail.so` → `resources/`).

use std::ffi::{c_char, c_int, c_void, CStr};
use std::path::PathBuf;

/// Decodes `%XX` escapes.
fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .ok_or_else(|| format!("bad percent escape in `{s}`"))?;
            out.push(
                u8::from_str_radix(hex, 16).map_err(|_| format!("bad percent escape `%{hex}` in `{s}`"))?,
            );
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("`{s}` does not decode to UTF-8"))
}

/// The directory named by an FMI 2 resource URI: `file:///abs/dir`, `file://localhost/abs/dir`,
/// `file:/abs/dir`, with or without a trailing slash, percent-encoded.
pub fn dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location `{uri}` is not a file: URI"))?;
    let path = if let Some(authority) = rest.strip_prefix("//") {
        let slash = authority
            .find('/')
            .ok_or_else(|| format!("resource URI `{uri}` has no path"))?;
        let host = &authority[..slash];
        if !(host.is_empty() || host == "localhost") {
            return Err(format!(
                "resource URI `{uri}` names host `{host}`; only local files are supported"
            ));
        }
        &authority[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("resource URI `{uri}` has a relative path"));
    }
    Ok(PathBuf::from(percent_decode(path)?))
}

#[repr(C)]
struct DlInfo {
    fname: *const c_char,
    fbase: *mut c_void,
    sname: *const c_char,
    saddr: *mut c_void,
}

extern "C" {
    fn dladdr(addr: *const c_void, info: *mut DlInfo) -> c_int;
}

/// `resources/` of the FMU this library was loaded from (two levels above the library).
pub fn dir_next_to_library() -> Result<PathBuf, String> {
    let mut info = DlInfo {
        fname: std::ptr::null(),
        fbase: std::ptr::null_mut(),
        sname: std::ptr::null(),
        saddr: std::ptr::null_mut(),
    };
    // SAFETY: dladdr only reads the address and fills `info`.
    let found = unsafe { dladdr(dir_next_to_library as *const c_void, &mut info) };
    if found == 0 || info.fname.is_null() {
        return Err("no resource location was given and the library's own path is unknown".into());
    }
    // SAFETY: dladdr returns a NUL-terminated path owned by the loader.
    let lib = PathBuf::from(
        unsafe { CStr::from_ptr(info.fname) }
            .to_string_lossy()
            .into_owned(),
    );
    let dir = lib
        .parent()
        .and_then(|p| p.parent())
        .and_then(|p| p.parent())
        .map(|p| p.join("resources"))
        .ok_or_else(|| {
            format!(
                "no resource location was given and {} is not inside an FMU",
                lib.display()
            )
        })?;
    if dir.is_dir() {
        Ok(dir)
    } else {
        Err(format!(
            "no resource location was given and {} does not exist",
            dir.display()
        ))
    }
}

/// Reads an optional C string from the importer.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uri_forms() {
        for uri in [
            "file:///tmp/a%20b/resources",
            "file:///tmp/a%20b/resources/",
            "file:/tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
        ] {
            let d = dir_from_uri(uri).unwrap();
            assert_eq!(d.join("x"), PathBuf::from("/tmp/a b/resources/x"), "{uri}");
        }
        assert!(dir_from_uri("http://x/y").is_err());
        assert!(dir_from_uri("file://server/share").is_err());
        assert!(dir_from_uri("file:///tmp/%zz").is_err());
    }
}
