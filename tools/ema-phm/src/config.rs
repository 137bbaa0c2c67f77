//! The study's settings (`StudyConfig`): sweep sizes, the Fig. 18 case, the identification
//! grid and the map sensitivity threshold.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyConfig {
    /// levels per fault in the single-fault sweep (plus the extra small BLDC levels)
    pub single_levels: usize,
    /// friction levels x coil levels of the default map campaign
    pub map_g1_levels: usize,
    pub map_g2_levels: usize,
    /// levels per fault for the other pairs of the pair search (0: skip the search)
    pub pair_g1_levels: usize,
    pub pair_g2_levels: usize,
    /// the Fig. 18 case
    pub fig18_friction: f64,
    pub fig18_coil: f64,
    pub fig18_eccentricity: f64,
    /// fine-grid resolution of the identification
    pub identify_resolution: usize,
    /// smallest change of C that counts as measurable: each fault of a usable map must move
    /// C by at least this much over the map (0.1 % of C)
    pub min_map_sensitivity: f64,
    /// the identification of friction, coil short (and phase) and eccentricity together, beyond
    /// the paper (None: skip it)
    pub three_fault: Option<crate::multi_fault::MultiFaultConfig>,
    /// reruns of the nominal case that give the noise floors (numerical and sensor noise)
    #[serde(default = "default_noise_reruns")]
    pub noise_reruns: usize,
    /// the sensor noise the study's parts are repeated with (None: skip that repetition)
    #[serde(default)]
    pub sensor_noise: Option<crate::multi_fault::SensorNoise>,
}

/// Ten reruns: the figure, and enough for 3 sigma to be known within about 25 %.
fn default_noise_reruns() -> usize {
    10
}

impl Default for StudyConfig {
    fn default() -> Self {
        StudyConfig {
            single_levels: 6,
            map_g1_levels: 8,
            map_g2_levels: 6,
            pair_g1_levels: 5,
            pair_g2_levels: 4,
            fig18_friction: 4.0,
            fig18_coil: 0.04,
            fig18_eccentricity: 0.05,
            identify_resolution: 241,
            min_map_sensitivity: 1e-3,
            three_fault: Some(Default::default()),
            noise_reruns: default_noise_reruns(),
            sensor_noise: Some(crate::multi_fault::SensorNoise::REALISTIC),
        }
    }
}

impl StudyConfig {
    /// A reduced but meaningful study for the test suite.
    pub fn quick() -> StudyConfig {
        StudyConfig {
            single_levels: 4,
            map_g1_levels: 5,
            map_g2_levels: 4,
            pair_g1_levels: 0,
            pair_g2_levels: 0,
            three_fault: None,
            noise_reruns: 4,
            sensor_noise: None,
            ..Default::default()
        }
    }
}
