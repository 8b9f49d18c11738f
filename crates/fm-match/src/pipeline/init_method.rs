//! [`InitMethod`]: how a match obtains its initial maps, in the ids of the
//! meshes as the user gave them.
//!
//! Each variant is one function of [`crate::init`] (which works on
//! processed ids); [`InitMethod::initialize`] converts the ids and calls
//! it. Adding an initialization is that function, a variant here and its
//! arms in the `match`es below (docs/architecture.md, "How to add an
//! initialization").

use crate::hypotheses::{self, LandmarkFreeOptions};
use crate::init::{self, DeriveMissing, InitialMaps, LandmarkInitOptions, WksInitOptions};
use crate::MatchError;
use fm_mesh::{VertexMap, VertexMapError};
use fm_spectral::Shape;
use serde_json::{json, Value};

/// How the initial maps are obtained. Vertex ids are those of the meshes as
/// given (original ids); maps are `VertexMap`s from the mesh named first
/// (`src_to_tgt`: one entry per source vertex, each a target vertex).
#[derive(Debug, Clone, PartialEq)]
pub enum InitMethod {
    /// A small functional map fitted from landmark-localized WKS (the
    /// paper's default; [`init::from_landmarks`]). `pairs`: `(source
    /// vertex, target vertex)`, at least `options.min_landmarks` distinct.
    Landmarks {
        pairs: Vec<(usize, usize)>,
        options: LandmarkInitOptions,
    },
    /// A larger map fitted from whole-shape WKS, no input needed
    /// ([`init::from_wks`]); weak on non-isometric pairs, and often a
    /// mirror image on near-symmetric ones.
    Wks(WksInitOptions),
    /// No input needed, for near-isometric pairs (the default without
    /// landmarks or maps; [`hypotheses::landmark_free`]): matchings of the
    /// shapes' geodesic extremities, each refined cheaply and scored
    /// without ground truth; the best one's landmarks then guide the
    /// refinement as user landmarks do (pinned when `options.pin`).
    LandmarkFree(LandmarkFreeOptions),
    /// Given map(s) ([`init::from_map`]): at least one direction, the
    /// other derived as `derive` says.
    Maps {
        src_to_tgt: Option<VertexMap>,
        tgt_to_src: Option<VertexMap>,
        derive: DeriveMissing,
    },
    /// For evaluation only: the ground truth, as dense maps in either or
    /// both directions, blurred through a `k x k` functional map
    /// ([`init::gt_blur`], the reference's "gt-blur-k").
    GroundTruthBlur {
        src_to_tgt: Option<VertexMap>,
        tgt_to_src: Option<VertexMap>,
        k: usize,
    },
}

impl InitMethod {
    /// Landmark pairs with the reference's fit ([`LandmarkInitOptions`]
    /// defaults).
    pub fn landmarks(pairs: Vec<(usize, usize)>) -> InitMethod {
        InitMethod::Landmarks {
            pairs,
            options: LandmarkInitOptions::default(),
        }
    }

    /// The whole-shape WKS fit with its defaults.
    pub fn wks() -> InitMethod {
        InitMethod::Wks(WksInitOptions::default())
    }

    /// The landmark-free start with its defaults.
    pub fn landmark_free() -> InitMethod {
        InitMethod::LandmarkFree(LandmarkFreeOptions::default())
    }

    /// The name of the summary's `init_kind`: `landmarks`, `wks`,
    /// `landmark_free`, `map`, `gt_blur`.
    pub fn kind(&self) -> &'static str {
        match self {
            InitMethod::Landmarks { .. } => "landmarks",
            InitMethod::Wks(_) => "wks",
            InitMethod::LandmarkFree(_) => "landmark_free",
            InitMethod::Maps { .. } => "map",
            InitMethod::GroundTruthBlur { .. } => "gt_blur",
        }
    }

    /// Check the ids against meshes of `n_src` and `n_tgt` vertices (as
    /// given, before preprocessing), before anything is computed.
    pub fn check(&self, n_src: usize, n_tgt: usize) -> Result<(), MatchError> {
        match self {
            InitMethod::Landmarks { pairs, options } => {
                init::check_landmarks(pairs, n_src, n_tgt, options.min_landmarks)
            }
            InitMethod::Wks(_) | InitMethod::LandmarkFree(_) => Ok(()),
            InitMethod::Maps {
                src_to_tgt,
                tgt_to_src,
                ..
            }
            | InitMethod::GroundTruthBlur {
                src_to_tgt,
                tgt_to_src,
                ..
            } => {
                if src_to_tgt.is_none() && tgt_to_src.is_none() {
                    return Err(MatchError::InvalidArgument(format!(
                        "the {} initialization needs at least one of src_to_tgt and tgt_to_src",
                        self.kind()
                    )));
                }
                let check = |map: &Option<VertexMap>, what: &str, n_from, n_to| match map {
                    Some(m) => check_sizes(m, what, n_from, n_to),
                    None => Ok(()),
                };
                check(src_to_tgt, "src_to_tgt", n_src, n_tgt)?;
                check(tgt_to_src, "tgt_to_src", n_tgt, n_src)
            }
        }
    }

    /// Lower the sizes this initialization asks of the basis to `k_max`;
    /// a sentence saying what was lowered, if anything.
    pub(crate) fn fit_basis_size(&mut self, k_max: usize) -> Option<String> {
        let (what, size) = match self {
            InitMethod::Landmarks { options, .. } => {
                ("the landmark fit's map size", &mut options.fit.fmap_size)
            }
            InitMethod::Wks(options) => ("the WKS fit's map size", &mut options.fit.fmap_size),
            InitMethod::GroundTruthBlur { k, .. } => ("the ground-truth blur's k", k),
            // Its cheap refinement's schedule is fitted to the meshes.
            InitMethod::LandmarkFree(_) => return None,
            InitMethod::Maps { derive, .. } => match derive {
                DeriveMissing::Spectral { k } => ("the spectral derivation's k", k),
                DeriveMissing::NearestImage => return None,
            },
        };
        (*size > k_max).then(|| {
            let old = std::mem::replace(size, k_max);
            format!("{what} is lowered from {old} to K={k_max}")
        })
    }

    /// The landmark pairs given to this initialization in processed ids
    /// (`None` for initializations without given landmarks; the
    /// landmark-free start finds its own in [`InitMethod::initialize`]).
    pub fn processed_landmarks(
        &self,
        shape_1: &Shape,
        shape_2: &Shape,
    ) -> Result<Option<Vec<(usize, usize)>>, MatchError> {
        match self {
            InitMethod::Landmarks { pairs, .. } => Ok(Some(shape_1.pairs_to_processed(
                pairs,
                shape_2,
                "landmarks",
            )?)),
            _ => Ok(None),
        }
    }

    /// The initial maps between the processed shapes (S1 = source), the
    /// summary's description of how they were obtained, and the landmarks
    /// that guide the refinement.
    pub fn initialize(&self, shape_1: &Shape, shape_2: &Shape) -> Result<Initialized, MatchError> {
        self.check(shape_1.n_original(), shape_2.n_original())?;
        let plain = |(maps, info): (InitialMaps, Value)| Initialized {
            maps,
            info,
            landmarks: None,
            origin: LandmarkOrigin::Given,
        };
        match self {
            InitMethod::Landmarks { pairs, options } => {
                let processed = shape_1.pairs_to_processed(pairs, shape_2, "landmarks")?;
                let maps = init::from_landmarks(shape_1, shape_2, &processed, options)?;
                let info =
                    json!({"method": "landmarks", "landmarks": pairs.len(), "options": options});
                Ok(Initialized {
                    maps,
                    info,
                    landmarks: Some(processed),
                    origin: LandmarkOrigin::Given,
                })
            }
            InitMethod::Wks(options) => {
                let maps = init::from_wks(shape_1, shape_2, options)?;
                Ok(plain((maps, json!({"method": "wks", "options": options}))))
            }
            InitMethod::LandmarkFree(options) => {
                let found = hypotheses::landmark_free(shape_1, shape_2, options)?;
                // The chosen landmarks in the user's ids, for the summary.
                let original = original_pairs(&found.pairs, shape_1, shape_2);
                let info = json!({
                    "method": "landmark_free",
                    "options": options,
                    "chosen": found.chosen,
                    "chosen_landmarks": original,
                    "hypotheses": found.scores,
                    "finalists": found.finalists,
                });
                Ok(Initialized {
                    maps: found.maps,
                    info,
                    landmarks: Some(found.pairs),
                    origin: LandmarkOrigin::Found { pin: options.pin },
                })
            }
            InitMethod::Maps {
                src_to_tgt,
                tgt_to_src,
                derive,
            } => {
                let (p2p_12, p2p_21) = processed_maps(shape_1, shape_2, src_to_tgt, tgt_to_src)?;
                let maps = init::from_map(
                    shape_1,
                    shape_2,
                    p2p_12.as_deref(),
                    p2p_21.as_deref(),
                    *derive,
                )?;
                let how = match derive {
                    DeriveMissing::NearestImage => "by the nearest image in 3-D".to_string(),
                    DeriveMissing::Spectral { k } => {
                        format!("through its {k} x {k} functional map")
                    }
                };
                let derived = match (src_to_tgt.is_some(), tgt_to_src.is_some()) {
                    (true, false) => json!(format!("tgt_to_src derived from src_to_tgt {how}")),
                    (false, true) => json!(format!("src_to_tgt derived from tgt_to_src {how}")),
                    _ => Value::Null,
                };
                Ok(plain((maps, json!({"method": "map", "derived": derived}))))
            }
            InitMethod::GroundTruthBlur {
                src_to_tgt,
                tgt_to_src,
                k,
            } => {
                let (p2p_12, p2p_21) = processed_maps(shape_1, shape_2, src_to_tgt, tgt_to_src)?;
                let maps =
                    init::gt_blur(shape_1, shape_2, p2p_12.as_deref(), p2p_21.as_deref(), *k)?;
                Ok(plain((maps, json!({"method": "gt_blur", "k": k}))))
            }
        }
    }
}

/// What [`InitMethod::initialize`] gives: the initial maps and the
/// landmarks that guide the refinement, processed ids.
#[derive(Debug, Clone)]
pub struct Initialized {
    pub maps: InitialMaps,
    /// The summary's `init`: how the maps were obtained.
    pub info: Value,
    /// Landmark pairs (given, or found by the landmark-free start).
    pub landmarks: Option<Vec<(usize, usize)>>,
    /// Where `landmarks` come from.
    pub origin: LandmarkOrigin,
}

/// Where the landmarks of a start come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LandmarkOrigin {
    /// The user's: pinned when the preset pins, their handedness checked.
    Given,
    /// Found without input (the landmark-free start): pinned only when
    /// `pin` and the preset pins; no handedness check (the hypotheses were
    /// already ranked by orientation).
    Found { pin: bool },
}

impl LandmarkOrigin {
    /// Whether the refinement may pin the landmarks (when its preset pins).
    pub fn pin(self) -> bool {
        match self {
            LandmarkOrigin::Given => true,
            LandmarkOrigin::Found { pin } => pin,
        }
    }
}

/// Landmark pairs in processed ids of `shape_1` and `shape_2` as pairs of
/// the user's (original) vertex ids.
pub(crate) fn original_pairs(
    pairs: &[(usize, usize)],
    shape_1: &Shape,
    shape_2: &Shape,
) -> Vec<(usize, usize)> {
    pairs
        .iter()
        .map(|&(a, b)| (shape_1.original_ids()[a], shape_2.original_ids()[b]))
        .collect()
}

fn check_sizes(map: &VertexMap, what: &str, n_from: usize, n_to: usize) -> Result<(), MatchError> {
    if map.n_from() != n_from {
        return Err(VertexMapError::Length {
            what: what.to_string(),
            len: map.n_from(),
            expected: n_from,
        }
        .into());
    }
    if map.n_to() != n_to {
        return Err(MatchError::InvalidArgument(format!(
            "{what} points into a mesh of {} vertices, but that mesh has {n_to}",
            map.n_to()
        )));
    }
    Ok(())
}

/// Both given directions (original ids) on the processed meshes.
type ProcessedPair = (Option<Vec<usize>>, Option<Vec<usize>>);

fn processed_maps(
    shape_1: &Shape,
    shape_2: &Shape,
    src_to_tgt: &Option<VertexMap>,
    tgt_to_src: &Option<VertexMap>,
) -> Result<ProcessedPair, MatchError> {
    let p2p_12 = match src_to_tgt {
        Some(m) => Some(shape_1.map_from_original(m.as_slice(), shape_2, "src_to_tgt")?),
        None => None,
    };
    let p2p_21 = match tgt_to_src {
        Some(m) => Some(shape_2.map_from_original(m.as_slice(), shape_1, "tgt_to_src")?),
        None => None,
    };
    Ok((
        p2p_12.map(VertexMap::into_vec),
        p2p_21.map(VertexMap::into_vec),
    ))
}
