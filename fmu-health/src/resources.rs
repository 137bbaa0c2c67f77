//! Reading the fault maps from the FMU's `resources/` folder: the one place the health FMU
//! does I/O (`phm` does none). The importer passes the folder as a URI
//! (`fmuResourceLocation`, e.g. `file:///tmp/fmpy-x/resources`); the maps are
//! `health_maps.json` in it, written by `ema-phm maps --health` at packaging time.

use std::path::PathBuf;

use fmi_layer_common::ModelError;
use phm::online::HealthMaps;

/// The maps' file name inside `resources/`.
pub const MAPS_FILE: &str = "health_maps.json";

/// The local path of a `file:` URI (RFC 8089 forms `file:///p`, `file://localhost/p`,
/// `file:/p`, Windows `file:///C:/p`), percent-escapes decoded; a plain path is taken as is.
pub fn path_of_uri(uri: &str) -> Result<PathBuf, ModelError> {
    let Some(rest) = uri.strip_prefix("file:") else {
        return Ok(PathBuf::from(uri));
    };
    let rest = rest.strip_prefix("//localhost").or_else(|| rest.strip_prefix("//")).unwrap_or(rest);
    let bytes = rest.as_bytes();
    // "/C:/dir" is a Windows drive path: the leading slash is not part of it
    let rest = if bytes.len() >= 3 && bytes[0] == b'/' && bytes[1].is_ascii_alphabetic() && bytes[2] == b':' {
        &rest[1..]
    } else {
        rest
    };
    let raw = rest.as_bytes();
    let mut out = Vec::with_capacity(raw.len());
    let mut i = 0;
    while i < raw.len() {
        if raw[i] == b'%' {
            let hex = rest.get(i + 1..i + 3).unwrap_or("");
            let v = u8::from_str_radix(hex, 16)
                .map_err(|_| ModelError(format!("fmuResourceLocation {uri:?}: bad percent-escape %{hex}")))?;
            out.push(v);
            i += 3;
        } else {
            out.push(raw[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).map_err(|_| ModelError(format!("fmuResourceLocation {uri:?} is not UTF-8")))?;
    Ok(PathBuf::from(s))
}

/// The maps in the resources folder at `location`, checked.
pub fn load_maps(location: Option<&str>) -> Result<HealthMaps, ModelError> {
    let uri = location.ok_or_else(|| {
        ModelError("fmuResourceLocation was NULL: the fault maps resources/health_maps.json cannot be found".into())
    })?;
    let file = path_of_uri(uri)?.join(MAPS_FILE);
    let text = std::fs::read_to_string(&file)
        .map_err(|e| ModelError(format!("cannot read the fault maps {}: {e}", file.display())))?;
    let maps: HealthMaps = serde_json::from_str(&text)
        .map_err(|e| ModelError(format!("the fault maps {} are not valid: {e}", file.display())))?;
    maps.check().map_err(|e| ModelError(format!("the fault maps {}: {e}", file.display())))?;
    Ok(maps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris() {
        assert_eq!(path_of_uri("file:///tmp/a%20b/resources").unwrap(), PathBuf::from("/tmp/a b/resources"));
        assert_eq!(path_of_uri("file:/tmp/r/").unwrap(), PathBuf::from("/tmp/r/"));
        assert_eq!(path_of_uri("file://localhost/tmp/r").unwrap(), PathBuf::from("/tmp/r"));
        assert_eq!(path_of_uri("file:///C:/x/resources").unwrap(), PathBuf::from("C:/x/resources"));
        assert_eq!(path_of_uri("/plain/path").unwrap(), PathBuf::from("/plain/path"));
        assert!(path_of_uri("file:///tmp/%zz").is_err());
        let e = load_maps(Some("file:///nonexistent-dir")).unwrap_err().0;
        assert!(e.contains("/nonexistent-dir/health_maps.json"), "{e}");
    }
}
