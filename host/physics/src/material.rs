//! Fabric materials: orthotropic plane-stress constants, the preset table and
//! user materials read from TOML.
//!
//! Panel (material) frame: x = warp, y = weft. Constants are SI: moduli in Pa,
//! thickness in m. Poisson's ratio `nu_warp_weft` is νxy = −ε_y/ε_x under a
//! warp-direction stress; the reciprocal νyx = νxy·Ey/Ex follows from symmetry of
//! the compliance.

use std::collections::BTreeMap;

use nalgebra::Matrix3;
use serde::Deserialize;

use super::PhysicsError;

/// An orthotropic fabric membrane in plane stress, in its panel frame (x = warp).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name as given in the table or the TOML file.
    pub name: String,
    /// Young's modulus along the warp (panel x), Pa.
    pub e_warp_pa: f64,
    /// Young's modulus along the weft (panel y), Pa.
    pub e_weft_pa: f64,
    /// Major Poisson ratio νxy (weft contraction under warp stress), dimensionless.
    pub nu_warp_weft: f64,
    /// In-plane shear modulus Gxy, Pa.
    pub g_pa: f64,
    /// Membrane thickness, m.
    pub thickness_m: f64,
}

/// One material as written by a user (TOML table or scene entry). Moduli in Pa,
/// thickness in m.
///
/// When both Poisson ratios are given they are made reciprocal with
/// [`symmetrized_poisson`]; when `g_pa` is missing, Huber's estimate
/// [`huber_shear_modulus`] is used.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus along the warp, Pa.
    pub e_warp_pa: f64,
    /// Young's modulus along the weft, Pa (defaults to `e_warp_pa`: isotropic).
    pub e_weft_pa: Option<f64>,
    /// Measured νxy (weft contraction under warp stress).
    pub nu_warp_weft: f64,
    /// Measured νyx (warp contraction under weft stress); optional.
    pub nu_weft_warp: Option<f64>,
    /// Shear modulus, Pa; optional.
    pub g_pa: Option<f64>,
    /// Thickness, m.
    pub thickness_m: f64,
}

/// Makes a measured Poisson pair reciprocal (νxy/Ex = νyx/Ey), as a positive
/// definite compliance requires.
///
/// The off-diagonal compliance is replaced by the geometric mean of the two
/// measured ones, s₁₂ = √((νxy/Ex)(νyx/Ey)). This keeps the product νxy·νyx —
/// the only combination that enters the plane-stress denominator 1 − νxy·νyx —
/// exactly as measured, and treats both tests alike. Returns νxy.
pub fn symmetrized_poisson(e_x: f64, e_y: f64, nu_xy: f64, nu_yx: f64) -> f64 {
    e_x * ((nu_xy / e_x) * (nu_yx / e_y)).sqrt()
}

/// Huber's shear modulus for an orthotropic sheet without a shear test,
/// G = √(Ex·Ey) / (2(1 + √(νxy·νyx))), Pa.
///
/// It reduces to the isotropic E/(2(1+ν)) when Ex = Ey, and is the usual
/// estimate for plates and woven sheets whose shear was not measured (the paper
/// gives no shear modulus).
pub fn huber_shear_modulus(e_x: f64, e_y: f64, nu_xy: f64) -> f64 {
    let nu_yx = nu_xy * e_y / e_x;
    (e_x * e_y).sqrt() / (2.0 * (1.0 + (nu_xy * nu_yx).sqrt()))
}

impl MaterialSpec {
    /// The validated material named `name`.
    pub fn build(&self, name: &str) -> Result<Material, PhysicsError> {
        let e_x = self.e_warp_pa;
        let e_y = self.e_weft_pa.unwrap_or(e_x);
        let nu_xy = match self.nu_weft_warp {
            Some(nu_yx) => {
                check(name, "nu_weft_warp", nu_yx, nu_yx >= 0.0)?;
                check(
                    name,
                    "nu_warp_weft",
                    self.nu_warp_weft,
                    self.nu_warp_weft >= 0.0,
                )?;
                symmetrized_poisson(e_x, e_y, self.nu_warp_weft, nu_yx)
            }
            None => self.nu_warp_weft,
        };
        let m = Material {
            name: name.to_string(),
            e_warp_pa: e_x,
            e_weft_pa: e_y,
            nu_warp_weft: nu_xy,
            g_pa: self
                .g_pa
                .unwrap_or_else(|| huber_shear_modulus(e_x, e_y, nu_xy)),
            thickness_m: self.thickness_m,
        };
        m.validate()?;
        Ok(m)
    }
}

fn check(name: &str, field: &'static str, value: f64, ok: bool) -> Result<(), PhysicsError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(PhysicsError::BadMaterial {
            name: name.to_string(),
            field,
            value,
        })
    }
}

impl Material {
    /// The paper's calibrated cotton (§7): Ex 178.34 MPa, Ey 98.14 MPa, measured
    /// νx 0.39, νy 0.25 (symmetrized to νxy ≈ 0.421, νyx ≈ 0.232), h 0.59 mm, and
    /// Huber's G ≈ 50.4 MPa.
    pub fn cotton() -> Material {
        MaterialSpec {
            e_warp_pa: 178.34e6,
            e_weft_pa: Some(98.14e6),
            nu_warp_weft: 0.39,
            nu_weft_warp: Some(0.25),
            g_pa: None,
            thickness_m: 0.59e-3,
        }
        .build("cotton")
        .expect("the preset constants are valid")
    }

    /// An isotropic membrane: E (Pa), ν, thickness (m); G = E/(2(1+ν)).
    pub fn isotropic(
        name: &str,
        e_pa: f64,
        nu: f64,
        thickness_m: f64,
    ) -> Result<Material, PhysicsError> {
        MaterialSpec {
            e_warp_pa: e_pa,
            e_weft_pa: None,
            nu_warp_weft: nu,
            nu_weft_warp: None,
            g_pa: None,
            thickness_m,
        }
        .build(name)
    }

    /// Minor Poisson ratio νyx = νxy·Ey/Ex.
    pub fn nu_weft_warp(&self) -> f64 {
        self.nu_warp_weft * self.e_weft_pa / self.e_warp_pa
    }

    /// Checks that every constant is finite and the stiffness is positive definite.
    pub fn validate(&self) -> Result<(), PhysicsError> {
        let n = &self.name;
        check(n, "e_warp_pa", self.e_warp_pa, self.e_warp_pa > 0.0)?;
        check(n, "e_weft_pa", self.e_weft_pa, self.e_weft_pa > 0.0)?;
        check(n, "g_pa", self.g_pa, self.g_pa > 0.0)?;
        check(n, "thickness_m", self.thickness_m, self.thickness_m > 0.0)?;
        let nn = self.nu_warp_weft * self.nu_weft_warp();
        check(
            n,
            "nu_warp_weft",
            self.nu_warp_weft,
            nn < 1.0 && self.nu_warp_weft > -1.0,
        )
    }

    /// Plane-stress stiffness in Voigt form (ε = [E₁₁, E₂₂, 2E₁₂]), Pa:
    ///
    /// C = 1/(1−νxy·νyx)·[[Ex, νyx·Ex, 0], [νxy·Ey, Ey, 0], [0, 0, G(1−νxy·νyx)]],
    /// symmetric because νyx·Ex = νxy·Ey.
    pub fn stiffness(&self) -> Matrix3<f64> {
        let (ex, ey, nxy) = (self.e_warp_pa, self.e_weft_pa, self.nu_warp_weft);
        let nyx = self.nu_weft_warp();
        let den = 1.0 - nxy * nyx;
        let c12 = nxy * ey / den;
        Matrix3::new(ex / den, c12, 0.0, c12, ey / den, 0.0, 0.0, 0.0, self.g_pa)
    }
}

/// The presets plus any user materials, looked up by name.
#[derive(Clone, Debug)]
pub struct MaterialTable {
    entries: BTreeMap<String, Material>,
}

impl Default for MaterialTable {
    fn default() -> Self {
        let mut entries = BTreeMap::new();
        entries.insert("cotton".to_string(), Material::cotton());
        Self { entries }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    material: BTreeMap<String, MaterialSpec>,
}

impl MaterialTable {
    /// The material called `name`.
    pub fn get(&self, name: &str) -> Result<&Material, PhysicsError> {
        self.entries
            .get(name)
            .ok_or_else(|| PhysicsError::UnknownMaterial {
                name: name.to_string(),
                known: self.entries.keys().cloned().collect::<Vec<_>>().join(", "),
            })
    }

    /// Adds (or replaces) the materials of a TOML document of the form
    /// `[material.NAME]` with the fields of [`MaterialSpec`].
    pub fn extend_from_toml(&mut self, text: &str) -> Result<(), PhysicsError> {
        let file: MaterialFile =
            toml::from_str(text).map_err(|e| PhysicsError::MaterialToml(e.to_string()))?;
        for (name, spec) in file.material {
            let m = spec.build(&name)?;
            self.entries.insert(name, m);
        }
        Ok(())
    }

    /// Names in the table, sorted.
    pub fn names(&self) -> Vec<&str> {
        self.entries.keys().map(String::as_str).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cotton_poisson_pair_is_reciprocal_and_keeps_the_measured_product() {
        let c = Material::cotton();
        assert!((c.nu_warp_weft / c.e_warp_pa - c.nu_weft_warp() / c.e_weft_pa).abs() < 1e-20);
        assert!((c.nu_warp_weft * c.nu_weft_warp() - 0.39 * 0.25).abs() < 1e-12);
        assert!((c.g_pa - 50.41e6).abs() < 0.01e6, "G = {}", c.g_pa);
        let k = c.stiffness();
        assert!((k - k.transpose()).norm() < 1e-6);
        assert!(k.symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn huber_is_the_isotropic_shear_modulus_for_equal_moduli() {
        let m = Material::isotropic("iso", 1e9, 0.3, 1e-3).unwrap();
        assert!((m.g_pa - 1e9 / 2.6).abs() < 1e-3);
    }

    #[test]
    fn user_materials_from_toml_and_bad_ones_are_named() {
        let mut t = MaterialTable::default();
        t.extend_from_toml(
            "[material.canvas]\ne_warp_pa = 2e8\ne_weft_pa = 1e8\nnu_warp_weft = 0.3\ng_pa = 4e7\nthickness_m = 5e-4\n",
        )
        .unwrap();
        assert_eq!(t.get("canvas").unwrap().g_pa, 4e7);
        assert_eq!(t.names(), vec!["canvas", "cotton"]);
        let e = t.get("silk").unwrap_err().to_string();
        assert!(e.contains("silk") && e.contains("cotton"), "{e}");
        let e = t
            .extend_from_toml(
                "[material.bad]\ne_warp_pa = 2e8\nnu_warp_weft = 0.3\nthickness_m = -1e-3\n",
            )
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad") && e.contains("thickness_m"), "{e}");
        assert!(t.extend_from_toml("[material.x]\nfoo = 1\n").is_err());
    }
}
