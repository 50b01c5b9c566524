//! Vehicle description: segments along x (aft end x = 0 to nose x = l), their sections,
//! materials and fuel regions. Read from TOML (`assets/vehicles/*.toml`) and validated.
//!
//! Mass per length ρ(x) = ρ*·A(x) + Σᵣ fᵣ·χᵣ(x), where χᵣ is 1 on the segments of fuel region r.
//! Within a segment A and I are smooth (constant, or polynomial in x); they may jump between
//! segments, and those jumps become point terms of ρ_x.

use crate::error::StructureError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use trajectory::InputError;

/// A vehicle file as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleConfig {
    /// Human-readable name.
    pub name: String,
    /// Default material of every segment.
    pub material: MaterialConfig,
    /// Segments from the aft end (x = 0) to the nose (x = l).
    pub segment: Vec<SegmentConfig>,
    /// Fuel regions.
    #[serde(default)]
    pub fuel: Vec<FuelConfig>,
    /// Skin materials the aerothermal model's walls may name (`[[skin_material]]`), besides
    /// the built-in library (`trajectory::aerothermal::Material`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skin_material: Vec<trajectory::MaterialConfig>,
}

/// Material constants; E(T) = E₀(1 + α_E (T − T_ref)) (paper Eq. 6).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    /// E₀ at the reference temperature (Pa).
    pub youngs_modulus_pa: f64,
    /// ρ* (kg/m³).
    pub density_kg_m3: f64,
    /// α_E (1/K), usually negative (softening).
    #[serde(default)]
    pub thermoelastic_coefficient_1_k: f64,
}

/// One segment.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentConfig {
    /// Name, used by fuel regions.
    pub name: String,
    /// Length along x (m).
    pub length_m: f64,
    /// Cross-section.
    pub section: SectionConfig,
    /// Material, if not the vehicle's default.
    #[serde(default)]
    pub material: Option<MaterialConfig>,
}

/// Cross-section shapes. Bending is in the plane of the height.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum SectionConfig {
    /// Thin or thick circular tube.
    CircularTube {
        /// Outer diameter (m).
        outer_diameter_m: f64,
        /// Wall thickness (m), at most half the diameter.
        wall_m: f64,
    },
    /// Rectangular tube.
    RectangularTube {
        /// Width, out of the bending plane (m).
        width_m: f64,
        /// Height, in the bending plane (m).
        height_m: f64,
        /// Wall thickness (m).
        wall_m: f64,
    },
    /// Square tube.
    SquareTube {
        /// Side (m).
        side_m: f64,
        /// Wall thickness (m).
        wall_m: f64,
    },
    /// A and I vary linearly from the end of the previous segment to the start of the next.
    Blend,
    /// Rectangular tube whose height varies linearly along the segment (a wedge).
    TaperedBox {
        /// Width (m).
        width_m: f64,
        /// Height at the aft end of the segment (m).
        height_start_m: f64,
        /// Height at the forward end of the segment (m).
        height_end_m: f64,
        /// Wall thickness (m).
        wall_m: f64,
    },
}

/// A fuel region: initial fuel mass per length on a set of segments.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FuelConfig {
    /// Name, used by the flight's burn schedule.
    pub name: String,
    /// Segment names.
    pub segments: Vec<String>,
    /// Initial fuel per length (kg/m).
    pub initial_kg_m: f64,
}

/// Section properties at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionProperties {
    /// Area A (m²).
    pub area_m2: f64,
    /// dA/dx (m).
    pub area_slope_m: f64,
    /// Second moment of area I (m⁴).
    pub second_moment_m4: f64,
    /// Width b across the bending plane (m): the outer diameter, side or width; the span of
    /// the two faces that carry an aerodynamic pressure (docs/model.md §3.9).
    pub width_m: f64,
}

/// The geometry of a segment once blends are resolved.
#[derive(Clone, Debug, PartialEq)]
enum Geometry {
    /// A, I and the width constant.
    Constant {
        area_m2: f64,
        second_moment_m4: f64,
        width_m: f64,
    },
    /// A, I and the width linear from start to end.
    Linear {
        area_m2: [f64; 2],
        second_moment_m4: [f64; 2],
        width_m: [f64; 2],
    },
    /// Rectangular tube of linearly varying height.
    TaperedBox {
        width_m: f64,
        height_m: [f64; 2],
        wall_m: f64,
    },
}

/// A validated segment.
#[derive(Clone, Debug)]
pub struct Segment {
    /// Name.
    pub name: String,
    /// Aft end (m).
    pub x_start_m: f64,
    /// Forward end (m).
    pub x_end_m: f64,
    /// Material.
    pub material: MaterialConfig,
    geometry: Geometry,
}

/// A validated fuel region.
#[derive(Clone, Debug)]
pub struct FuelRegion {
    /// Name.
    pub name: String,
    /// Indices into [`Vehicle::segments`].
    pub segments: Vec<usize>,
    /// Initial fuel per length (kg/m).
    pub initial_kg_m: f64,
}

/// A validated vehicle.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// Name.
    pub name: String,
    /// Where it was read from (for messages).
    pub source: PathBuf,
    /// Segments, aft first, contiguous from 0 to l.
    pub segments: Vec<Segment>,
    /// Fuel regions.
    pub fuel_regions: Vec<FuelRegion>,
    /// Skin materials of the vehicle file, by name (checked when a wall uses one).
    pub skin_materials: Vec<trajectory::MaterialConfig>,
}

fn rectangular_tube(width: f64, height: f64, wall: f64) -> (f64, f64) {
    let (bi, hi) = (width - 2.0 * wall, height - 2.0 * wall);
    let area = width * height - bi * hi;
    let second_moment = (width * height.powi(3) - bi * hi.powi(3)) / 12.0;
    (area, second_moment)
}

fn circular_tube(outer: f64, wall: f64) -> (f64, f64) {
    let inner = outer - 2.0 * wall;
    let area = std::f64::consts::PI / 4.0 * (outer.powi(2) - inner.powi(2));
    let second_moment = std::f64::consts::PI / 64.0 * (outer.powi(4) - inner.powi(4));
    (area, second_moment)
}

impl Geometry {
    fn at(&self, xi: f64, length_m: f64) -> SectionProperties {
        match *self {
            Geometry::Constant {
                area_m2,
                second_moment_m4,
                width_m,
            } => SectionProperties {
                area_m2,
                area_slope_m: 0.0,
                second_moment_m4,
                width_m,
            },
            Geometry::Linear {
                area_m2: a,
                second_moment_m4: i,
                width_m: b,
            } => SectionProperties {
                area_m2: a[0] + xi * (a[1] - a[0]),
                area_slope_m: (a[1] - a[0]) / length_m,
                second_moment_m4: i[0] + xi * (i[1] - i[0]),
                width_m: b[0] + xi * (b[1] - b[0]),
            },
            Geometry::TaperedBox {
                width_m,
                height_m: h,
                wall_m,
            } => {
                let height = h[0] + xi * (h[1] - h[0]);
                let (area_m2, second_moment_m4) = rectangular_tube(width_m, height, wall_m);
                // A = 2t(b + h) − 4t², so dA/dx = 2t·dh/dx.
                SectionProperties {
                    area_m2,
                    area_slope_m: 2.0 * wall_m * (h[1] - h[0]) / length_m,
                    second_moment_m4,
                    width_m,
                }
            }
        }
    }
}

impl Segment {
    /// Section properties at x inside the segment (clamped to it).
    pub fn section_at(&self, x_m: f64) -> SectionProperties {
        let length = self.x_end_m - self.x_start_m;
        let xi = ((x_m - self.x_start_m) / length).clamp(0.0, 1.0);
        self.geometry.at(xi, length)
    }

    /// Structural mass per length ρ*·A at x (kg/m).
    pub fn structural_kg_m(&self, x_m: f64) -> f64 {
        self.material.density_kg_m3 * self.section_at(x_m).area_m2
    }
}

/// Range of the segment lengths and outer section dimensions of a vehicle file (m). Wide
/// enough for any vehicle, narrow enough that M, C and K stay finite (and no area rounds to 0).
pub const LENGTH_RANGE_M: [f64; 2] = [1e-6, 1e4];

/// Thinnest wall, as a fraction of the smallest outer dimension of its section: a thinner one
/// would lose A and I to rounding (A = outer − inner area).
pub const MIN_WALL_FRACTION: f64 = 1e-6;

/// Largest Young's modulus E₀ (Pa); stiffer than any material (diamond: 1.2e12 Pa).
pub const MAX_YOUNGS_MODULUS_PA: f64 = 1e13;

/// Largest density ρ* (kg/m³); denser than any material (osmium: 2.26e4 kg/m³).
pub const MAX_DENSITY_KG_M3: f64 = 1e5;

/// Largest initial fuel per length of a fuel region (kg/m).
pub const MAX_FUEL_KG_M: f64 = 1e6;

/// A range bound as people write it: 0.4, 10000, 1e-6, 1e13.
fn bound(x: f64) -> String {
    if x == 0.0 || (1e-3..1e5).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `value` finite, > 0 (`min` = None) or ≥ `min`, and ≤ `max`; the message gives the range.
fn check_range(
    file: &Path,
    key: &str,
    value: f64,
    min: Option<f64>,
    max: f64,
    unit: &str,
) -> Result<(), StructureError> {
    let low_ok = match min {
        Some(min) => value >= min,
        None => value > 0.0,
    };
    if value.is_finite() && low_ok && value <= max {
        return Ok(());
    }
    let range = match min {
        Some(0.0) => format!(">= 0, at most {} {unit}", bound(max)),
        Some(min) => format!("> 0, from {} to {} {unit}", bound(min), bound(max)),
        None => format!("> 0, at most {} {unit}", bound(max)),
    };
    Err(InputError::invalid(file, key, value, format!("a finite number {range}")).into())
}

fn check_length(file: &Path, key: &str, value: f64) -> Result<(), StructureError> {
    let [min, max] = LENGTH_RANGE_M;
    check_range(file, key, value, Some(min), max, "m")
}

fn check_wall(file: &Path, key: &str, wall: f64, smallest_side: f64) -> Result<(), StructureError> {
    let (min, max) = (MIN_WALL_FRACTION * smallest_side, 0.5 * smallest_side);
    if !(wall.is_finite() && wall >= min && wall <= max) {
        return Err(InputError::invalid(
            file,
            key,
            wall,
            format!(
                "a thickness in [{}, {}] m: at least {} of and at most half the smallest outer \
                 dimension",
                bound(min),
                bound(max),
                bound(MIN_WALL_FRACTION)
            ),
        )
        .into());
    }
    Ok(())
}

fn check_material(file: &Path, key: &str, m: &MaterialConfig) -> Result<(), StructureError> {
    check_range(
        file,
        &format!("{key}.youngs_modulus_pa"),
        m.youngs_modulus_pa,
        None,
        MAX_YOUNGS_MODULUS_PA,
        "Pa",
    )?;
    check_range(
        file,
        &format!("{key}.density_kg_m3"),
        m.density_kg_m3,
        None,
        MAX_DENSITY_KG_M3,
        "kg/m³",
    )?;
    let alpha = m.thermoelastic_coefficient_1_k;
    if !alpha.is_finite() || alpha.abs() >= 1e-2 {
        return Err(InputError::invalid(
            file,
            format!("{key}.thermoelastic_coefficient_1_k"),
            alpha,
            "a finite number in (-0.01, 0.01) 1/K",
        )
        .into());
    }
    Ok(())
}

impl Vehicle {
    /// Read and validate a vehicle file.
    pub fn from_file(path: &Path) -> Result<Self, StructureError> {
        let io = |cause| StructureError::Io {
            file: path.to_path_buf(),
            cause,
        };
        // Regular files only: a device (/dev/zero) would be read until memory runs out, a FIFO
        // would block.
        if !std::fs::metadata(path).map_err(io)?.is_file() {
            return Err(io(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a regular file; expected a vehicle TOML file",
            )));
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Self::from_toml_str(&text, path)
    }

    /// Parse and validate TOML text; `source` names it in messages.
    pub fn from_toml_str(text: &str, source: &Path) -> Result<Self, StructureError> {
        let config: VehicleConfig =
            toml::from_str(text).map_err(|e| InputError::parse(source, e))?;
        Self::from_config(&config, source)
    }

    /// Validate a parsed configuration.
    pub fn from_config(config: &VehicleConfig, source: &Path) -> Result<Self, StructureError> {
        let file = source;
        check_material(file, "material", &config.material)?;
        if config.segment.is_empty() {
            return Err(
                InputError::invalid(file, "segment", "[]", "at least one [[segment]]").into(),
            );
        }
        // First pass: explicit geometries; blends resolved after.
        let mut geometries: Vec<Option<Geometry>> = Vec::new();
        for (k, seg) in config.segment.iter().enumerate() {
            let key = format!("segment[{k}]");
            check_length(file, &format!("{key}.length_m"), seg.length_m)?;
            if let Some(m) = &seg.material {
                check_material(file, &format!("{key}.material"), m)?;
            }
            if config.segment[..k].iter().any(|s| s.name == seg.name) {
                return Err(InputError::invalid(
                    file,
                    format!("{key}.name"),
                    format!("{:?}", seg.name),
                    "a name not used by another segment",
                )
                .into());
            }
            geometries.push(section_geometry(
                file,
                &format!("{key}.section"),
                &seg.section,
            )?);
        }
        let segments = place_segments(file, config, &geometries)?;
        let fuel_regions = fuel_regions(file, config, &segments)?;
        Ok(Self {
            name: config.name.clone(),
            source: source.to_path_buf(),
            segments,
            fuel_regions,
            skin_materials: config.skin_material.clone(),
        })
    }

    /// Length l (m).
    pub fn length_m(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.x_end_m)
    }

    /// Index of the segment containing x (the forward one at a boundary).
    pub fn segment_index_at(&self, x_m: f64) -> usize {
        self.segments
            .iter()
            .position(|s| x_m < s.x_end_m)
            .unwrap_or(self.segments.len() - 1)
    }

    /// Segment boundaries, 0 and l included.
    pub fn breakpoints_m(&self) -> Vec<f64> {
        let mut points = vec![0.0];
        points.extend(self.segments.iter().map(|s| s.x_end_m));
        points
    }

    /// ρ(x) = ρ*·A(x) + Σᵣ fᵣ·χᵣ(x) at x on segment `segment` (kg/m), with `fuel_kg_m` per
    /// fuel region: the structure's mass per length plus the fuel of each region over it.
    pub fn mass_per_length_kg_m(&self, segment: usize, x_m: f64, fuel_kg_m: &[f64]) -> f64 {
        let mut rho = self.segments[segment].structural_kg_m(x_m);
        for (region, &f) in self.fuel_regions.iter().zip(fuel_kg_m) {
            if region.segments.contains(&segment) {
                rho += f;
            }
        }
        rho
    }

    /// Initial fuel per region (kg/m).
    pub fn initial_fuel_kg_m(&self) -> Vec<f64> {
        self.fuel_regions.iter().map(|r| r.initial_kg_m).collect()
    }

    /// Fuel regions as (name, initial kg/m), the form the trajectory takes.
    pub fn fuel_region_list(&self) -> Vec<(String, f64)> {
        self.fuel_regions
            .iter()
            .map(|r| (r.name.clone(), r.initial_kg_m))
            .collect()
    }

    /// Length, segments and fuel regions: what the flight needs to know of the vehicle.
    pub fn outline(&self) -> trajectory::VehicleOutline {
        trajectory::VehicleOutline {
            length_m: self.length_m(),
            segments: self
                .segments
                .iter()
                .map(|s| trajectory::SegmentOutline {
                    name: s.name.clone(),
                    x_start_m: s.x_start_m,
                    x_end_m: s.x_end_m,
                })
                .collect(),
            fuel_regions: self.fuel_region_list(),
            skin_materials: self.skin_materials.clone(),
        }
    }

    /// The built-in default vehicle (docs/model.md §7), the same as `assets/vehicles/x51a.toml`.
    pub fn x51a() -> Self {
        let text = include_str!("../data/x51a.toml");
        Self::from_toml_str(text, Path::new("assets/vehicles/x51a.toml"))
            .expect("the bundled default vehicle is valid")
    }
}

/// The geometry of one section as written (checked), None for a blend (resolved from its
/// neighbours by [`place_segments`]); `key` names the section in messages.
fn section_geometry(
    file: &Path,
    key: &str,
    section: &SectionConfig,
) -> Result<Option<Geometry>, StructureError> {
    Ok(match *section {
        SectionConfig::CircularTube {
            outer_diameter_m,
            wall_m,
        } => {
            check_length(file, &format!("{key}.outer_diameter_m"), outer_diameter_m)?;
            check_wall(file, &format!("{key}.wall_m"), wall_m, outer_diameter_m)?;
            let (area_m2, second_moment_m4) = circular_tube(outer_diameter_m, wall_m);
            Some(Geometry::Constant {
                area_m2,
                second_moment_m4,
                width_m: outer_diameter_m,
            })
        }
        SectionConfig::RectangularTube {
            width_m,
            height_m,
            wall_m,
        } => {
            check_length(file, &format!("{key}.width_m"), width_m)?;
            check_length(file, &format!("{key}.height_m"), height_m)?;
            check_wall(
                file,
                &format!("{key}.wall_m"),
                wall_m,
                width_m.min(height_m),
            )?;
            let (area_m2, second_moment_m4) = rectangular_tube(width_m, height_m, wall_m);
            Some(Geometry::Constant {
                area_m2,
                second_moment_m4,
                width_m,
            })
        }
        SectionConfig::SquareTube { side_m, wall_m } => {
            check_length(file, &format!("{key}.side_m"), side_m)?;
            check_wall(file, &format!("{key}.wall_m"), wall_m, side_m)?;
            let (area_m2, second_moment_m4) = rectangular_tube(side_m, side_m, wall_m);
            Some(Geometry::Constant {
                area_m2,
                second_moment_m4,
                width_m: side_m,
            })
        }
        SectionConfig::TaperedBox {
            width_m,
            height_start_m,
            height_end_m,
            wall_m,
        } => {
            check_length(file, &format!("{key}.width_m"), width_m)?;
            check_length(file, &format!("{key}.height_start_m"), height_start_m)?;
            check_length(file, &format!("{key}.height_end_m"), height_end_m)?;
            let smallest = width_m.min(height_start_m).min(height_end_m);
            check_wall(file, &format!("{key}.wall_m"), wall_m, smallest)?;
            Some(Geometry::TaperedBox {
                width_m,
                height_m: [height_start_m, height_end_m],
                wall_m,
            })
        }
        SectionConfig::Blend => None,
    })
}

/// The segments placed end to end from x = 0, blends made linear between their neighbours' ends.
fn place_segments(
    file: &Path,
    config: &VehicleConfig,
    geometries: &[Option<Geometry>],
) -> Result<Vec<Segment>, StructureError> {
    let mut segments = Vec::with_capacity(config.segment.len());
    let mut x = 0.0;
    for (k, seg) in config.segment.iter().enumerate() {
        let key = format!("segment[{k}].section");
        let length = seg.length_m;
        let geometry = match &geometries[k] {
            Some(g) => g.clone(),
            None => {
                let neighbour =
                    |j: Option<usize>| j.and_then(|j| geometries.get(j).cloned().flatten());
                let (Some(before), Some(after)) =
                    (neighbour(k.checked_sub(1)), neighbour(Some(k + 1)))
                else {
                    return Err(InputError::invalid(
                        file,
                        format!("{key}.shape"),
                        "\"blend\"",
                        "a non-blend segment on both sides of a blend",
                    )
                    .into());
                };
                let prev_len = config.segment[k - 1].length_m;
                let next_len = config.segment[k + 1].length_m;
                let start = before.at(1.0, prev_len);
                let end = after.at(0.0, next_len);
                Geometry::Linear {
                    area_m2: [start.area_m2, end.area_m2],
                    second_moment_m4: [start.second_moment_m4, end.second_moment_m4],
                    width_m: [start.width_m, end.width_m],
                }
            }
        };
        segments.push(Segment {
            name: seg.name.clone(),
            x_start_m: x,
            x_end_m: x + length,
            material: seg.material.unwrap_or(config.material),
            geometry,
        });
        x += length;
    }
    Ok(segments)
}

/// The fuel regions, each on the named segments (unique names, fuel in range).
fn fuel_regions(
    file: &Path,
    config: &VehicleConfig,
    segments: &[Segment],
) -> Result<Vec<FuelRegion>, StructureError> {
    let mut fuel_regions = Vec::with_capacity(config.fuel.len());
    for (k, fuel) in config.fuel.iter().enumerate() {
        let key = format!("fuel[{k}]");
        check_range(
            file,
            &format!("{key}.initial_kg_m"),
            fuel.initial_kg_m,
            Some(0.0),
            MAX_FUEL_KG_M,
            "kg/m",
        )?;
        if config.fuel[..k].iter().any(|f| f.name == fuel.name) {
            return Err(InputError::invalid(
                file,
                format!("{key}.name"),
                format!("{:?}", fuel.name),
                "a name not used by another fuel region",
            )
            .into());
        }
        let mut indices = Vec::new();
        for (s, name) in fuel.segments.iter().enumerate() {
            let Some(index) = segments.iter().position(|seg| &seg.name == name) else {
                let names: Vec<&str> = segments.iter().map(|s| s.name.as_str()).collect();
                return Err(InputError::invalid(
                    file,
                    format!("{key}.segments[{s}]"),
                    format!("{name:?}"),
                    format!("one of the segment names {names:?}"),
                )
                .into());
            };
            if !indices.contains(&index) {
                indices.push(index);
            }
        }
        if indices.is_empty() {
            return Err(InputError::invalid(
                file,
                format!("{key}.segments"),
                "[]",
                "at least one segment name",
            )
            .into());
        }
        fuel_regions.push(FuelRegion {
            name: fuel.name.clone(),
            segments: indices,
            initial_kg_m: fuel.initial_kg_m,
        });
    }
    Ok(fuel_regions)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_vehicle_geometry() {
        let v = Vehicle::x51a();
        assert_eq!(v.length_m(), 8.0);
        // a: π/4 (0.8² − 0.64²) = 0.180956 m² (closed form of the tube)
        let a = v.segments[0].section_at(1.0);
        assert!((a.area_m2 - std::f64::consts::PI / 4.0 * (0.64 - 0.4096)).abs() < 1e-12);
        // c: 0.8² − 0.7² = 0.15 m²
        let c = v.segments[2].section_at(5.0);
        assert!((c.area_m2 - 0.15).abs() < 1e-12);
        // b blends a → c linearly: midpoint area is the mean.
        let b = v.segments[1].section_at(2.75);
        assert!((b.area_m2 - 0.5 * (a.area_m2 + c.area_m2)).abs() < 1e-12);
        // d at the nose: 0.8 × 0.16 with wall 0.08 is solid, A = 0.128 m².
        let d = v.segments[3].section_at(8.0);
        assert!((d.area_m2 - 0.128).abs() < 1e-12);
        assert_eq!(v.fuel_regions[0].segments, vec![0, 1]);
    }

    #[test]
    fn bad_values_name_file_key_and_range() {
        let good = include_str!("../data/x51a.toml");
        let cases = [
            ("length_m = 2.0", "length_m = -2.0", "segment[0].length_m"),
            (
                "youngs_modulus_pa = 100e9",
                "youngs_modulus_pa = 0.0",
                "material.youngs_modulus_pa",
            ),
            ("wall_m = 0.05", "wall_m = 0.5", "segment[2].section.wall_m"),
            (
                "initial_kg_m = 250.8",
                "initial_kg_m = -1.0",
                "fuel[0].initial_kg_m",
            ),
        ];
        for (from, to, key) in cases {
            assert!(good.contains(from), "fixture lost {from}");
            let text = good.replacen(from, to, 1);
            let err = Vehicle::from_toml_str(&text, Path::new("v.toml"))
                .expect_err(to)
                .to_string();
            assert!(err.contains("v.toml") && err.contains(key), "{err}");
            assert!(err.contains(": expected "), "{err}");
        }
        let unknown = good.replacen("wall_m = 0.05", "wall_m = 0.05\nthickness = 1", 1);
        let err = Vehicle::from_toml_str(&unknown, Path::new("v.toml"))
            .expect_err("unknown key")
            .to_string();
        assert!(err.contains("v.toml") && err.contains("thickness"), "{err}");
    }

    #[test]
    fn a_vehicle_file_that_is_not_a_regular_file_is_rejected() {
        // Found with the `scenario_loader` fuzz target's check
        // (fuzz/regressions/scenario_loader/vehicle-file-dev-zero.toml): `file = "/dev/zero"`
        // was read until memory ran out.
        for path in ["/dev/zero", "."] {
            let err = Vehicle::from_file(Path::new(path))
                .expect_err(path)
                .to_string();
            assert!(
                err.starts_with(&format!("{path}: cannot read: not a regular file")),
                "{err}"
            );
        }
    }

    #[test]
    fn values_whose_matrices_would_not_be_finite_are_rejected_with_the_range() {
        // Found with the `vehicle_loader` fuzz target's check (fuzz/regressions/vehicle_loader/):
        // each loaded, and gave NaN sections or non-finite M, C, K.
        let good = include_str!("../data/x51a.toml");
        let cases = [
            (
                "youngs_modulus_pa = 100e9",
                "youngs_modulus_pa = 1e300",
                "material.youngs_modulus_pa",
                "> 0, at most 1e13 Pa",
            ),
            (
                "density_kg_m3 = 600.0",
                "density_kg_m3 = 1e306",
                "material.density_kg_m3",
                "> 0, at most 1e5 kg/m³",
            ),
            (
                "length_m = 2.0",
                "length_m = 1e300",
                "segment[0].length_m",
                "> 0, from 1e-6 to 10000 m",
            ),
            (
                "outer_diameter_m = 0.8",
                "outer_diameter_m = 1e100",
                "segment[0].section.outer_diameter_m",
                "> 0, from 1e-6 to 10000 m",
            ),
            (
                "side_m = 0.8, wall_m = 0.05",
                "side_m = 0.8, wall_m = 1e-300",
                "segment[2].section.wall_m",
                "[8e-7, 0.4] m",
            ),
            (
                "initial_kg_m = 250.8",
                "initial_kg_m = 1e306",
                "fuel[0].initial_kg_m",
                ">= 0, at most 1e6 kg/m",
            ),
        ];
        for (from, to, key, range) in cases {
            assert!(good.contains(from), "fixture lost {from}");
            let text = good.replacen(from, to, 1);
            let err = Vehicle::from_toml_str(&text, Path::new("v.toml"))
                .expect_err(to)
                .to_string();
            assert!(
                err.contains("v.toml") && err.contains(key) && err.contains(range),
                "{err}"
            );
        }
    }
}
