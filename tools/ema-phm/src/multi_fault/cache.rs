//! The three-fault maps kept in a file, so that `ema-phm identify` builds them once (about
//! 2400 runs) and reads them afterwards. The file names what the maps were built from, the
//! two FMU archives (a digest of their bytes) and the settings; a file built from anything
//! else is rebuilt, never used.

use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::{build_maps, MultiFaultConfig, MultiFaultMaps};
use crate::sweep::Pair;
use crate::trace::Trace;

/// What a cached set of maps was built from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CacheKey {
    /// FNV-1a digest of the EMA FMU archive
    pub ema: String,
    /// FNV-1a digest of the monitor FMU archive
    pub monitor: String,
    /// the settings, as JSON
    pub config: String,
}

/// The file's content.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapsCache {
    /// what the maps were built from
    pub key: CacheKey,
    /// the maps and their error model
    pub maps: MultiFaultMaps,
}

/// 64-bit FNV-1a of a file's bytes, in hex: enough to tell two archives apart.
fn digest(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    Ok(format!("{h:016x}"))
}

fn key(pair: &Pair, cfg: &MultiFaultConfig) -> Result<CacheKey> {
    Ok(CacheKey {
        ema: digest(&pair.ema.path)?,
        monitor: digest(&pair.monitor.path)?,
        config: serde_json::to_string(cfg)?,
    })
}

/// How the maps were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// read from the cache file
    Read,
    /// built now (and written to the cache file if one was given)
    Built,
}

/// The maps from `cache` if it holds maps of these FMUs and settings, else built now and, if
/// `cache` is given, written there.
pub fn load_or_build(
    pair: &Pair,
    monitors: &[Trace],
    cfg: &MultiFaultConfig,
    cache: Option<&Path>,
) -> Result<(MultiFaultMaps, Source)> {
    let want = key(pair, cfg)?;
    if let Some(path) = cache.filter(|p| p.is_file()) {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        match serde_json::from_str::<MapsCache>(&text) {
            Ok(c) if c.key == want => return Ok((c.maps, Source::Read)),
            Ok(_) => log::warn!("{} holds maps of other FMUs or settings: building them again", path.display()),
            Err(e) => log::warn!("{} is no three-fault map file ({e}): building the maps again", path.display()),
        }
    }
    let maps = build_maps(pair, monitors, cfg)?;
    if let Some(path) = cache {
        let c = MapsCache { key: want, maps: maps.clone() };
        std::fs::write(path, serde_json::to_string(&c)?).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok((maps, Source::Built))
}
