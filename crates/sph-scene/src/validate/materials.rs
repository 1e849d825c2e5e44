//! The `materials` of a scene and the `gravity` their sound speeds may depend on.

use super::*;

/// Names unique, densities > 0, sound speeds and viscosities in range; `gravity` finite.
pub(super) fn check(scene: &Scene, dim: usize) -> Result<(), SceneError> {
    if scene.materials.is_empty() || scene.materials.len() > usize::from(u16::MAX) {
        return Err(SceneError::invalid(
            "materials",
            format!("{} materials", scene.materials.len()),
            "between 1 and 65535 materials",
        ));
    }
    let laminar = scene
        .viscosity
        .as_ref()
        .is_some_and(|v| v.0.get::<Laminar>().is_some());
    for (i, m) in scene.materials.iter().enumerate() {
        let at = |f: &str| format!("materials[{i}].{f}");
        if let Some(j) = scene.materials[..i].iter().position(|o| o.name == m.name) {
            return Err(SceneError::invalid(
                at("name"),
                format!("{:?}", m.name),
                format!("a name no other material has (materials[{j}] has it)"),
            ));
        }
        positive(&at("density"), m.density)?;
        match m.sound_speed {
            SoundSpeed::Fixed(c) => positive(&at("sound_speed"), c)?,
            SoundSpeed::SqrtGH(k) => {
                if !(1.0..=1000.0).contains(&k) {
                    return Err(SceneError::invalid(
                        at("sound_speed.SqrtGH"),
                        k,
                        "1 <= k <= 1000",
                    ));
                }
                let g = scene.gravity.as_deref().unwrap_or(&[]);
                if g.iter().all(|x| *x == 0.0) {
                    return Err(SceneError::invalid(
                        at("sound_speed"),
                        format!("SqrtGH({k})"),
                        "a nonzero `gravity`, or `Fixed(c0)`",
                    ));
                }
            }
        }
        if let Some(nu) = m.viscosity {
            if !(nu.is_finite() && nu >= 0.0) {
                return Err(SceneError::invalid(
                    at("viscosity"),
                    nu,
                    "a finite kinematic viscosity >= 0 (m^2/s)",
                ));
            }
            if !laminar {
                return Err(SceneError::invalid(
                    at("viscosity"),
                    nu,
                    "no viscosity here, or `viscosity: Laminar(...)` in the scene: only the Laminar model uses a material's viscosity",
                ));
            }
        }
    }
    if let Some(g) = &scene.gravity {
        finite_vec("gravity", g, dim)?;
    }
    Ok(())
}
