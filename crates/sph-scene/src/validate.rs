//! Checks of a parsed scene before anything is built: every value in range, geometry
//! consistent, every model's parameters valid.

use crate::error::SceneError;
use crate::schema::*;
use sph_models::prelude::*;

fn finite_vec(field: &str, v: &[f64], dim: usize) -> Result<(), SceneError> {
    if v.len() != dim || v.iter().any(|x| !x.is_finite()) {
        return Err(SceneError::invalid(
            field,
            format!("{v:?}"),
            format!("{dim} finite coordinates"),
        ));
    }
    Ok(())
}

fn positive(field: &str, x: f64) -> Result<(), SceneError> {
    if !(x.is_finite() && x > 0.0) {
        return Err(SceneError::invalid(
            field,
            x,
            format!("a finite {field} > 0"),
        ));
    }
    Ok(())
}

/// `prefix.min` and `prefix.max`: finite points with `max > min` in every coordinate.
fn ordered_box(prefix: &str, min: &[f64], max: &[f64], dim: usize) -> Result<(), SceneError> {
    finite_vec(&format!("{prefix}.min"), min, dim)?;
    finite_vec(&format!("{prefix}.max"), max, dim)?;
    if (0..dim).any(|a| max[a] <= min[a]) {
        return Err(SceneError::invalid(
            format!("{prefix}.max"),
            format!("{max:?}"),
            format!("greater than {prefix}.min = {min:?} in every coordinate"),
        ));
    }
    Ok(())
}

fn model_check(prefix: String, entry: &ModelEntry) -> Result<(), SceneError> {
    entry.validate().map_err(|e| SceneError::from((prefix, e)))
}

/// Checks every field of `scene`.
pub fn validate(scene: &Scene) -> Result<(), SceneError> {
    let dim = scene.dimension as usize;
    if dim != 2 && dim != 3 {
        return Err(SceneError::invalid("dimension", scene.dimension, "2 or 3"));
    }
    positive("resolution.dx", scene.resolution.dx)?;
    let (lo, hi) = H_FACTOR_RANGE;
    let hf = scene.resolution.h_factor;
    if !(lo..=hi).contains(&hf) {
        return Err(SceneError::invalid(
            "resolution.h_factor",
            hf,
            format!("{lo} <= h_factor <= {hi}"),
        ));
    }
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
    ordered_box("tank", &scene.tank.min, &scene.tank.max, dim)?;
    let support = scene.kernel.support() * scene.resolution.h_factor * scene.resolution.dx;
    for (k, axis) in scene.tank.periodic.iter().enumerate() {
        let a = axis.index();
        let at = format!("tank.periodic[{k}]");
        if a >= dim {
            return Err(SceneError::invalid(
                at,
                format!("{axis:?}"),
                format!("an axis of a {dim}D scene"),
            ));
        }
        if scene.tank.periodic[..k].contains(axis) {
            return Err(SceneError::invalid(
                at,
                format!("{axis:?}"),
                "each axis once",
            ));
        }
        let period = scene.tank.max[a] - scene.tank.min[a];
        if period < 3.0 * support {
            return Err(SceneError::invalid(
                at,
                format!("{axis:?} with a period of {period} m"),
                format!(
                    "a period of at least three kernel supports ({:.4} m)",
                    3.0 * support
                ),
            ));
        }
    }
    for (i, block) in scene.blocks.iter().enumerate() {
        let at = |f: &str| format!("blocks[{i}].{f}");
        if let Some(name) = block.material()
            && !scene.materials.iter().any(|m| m.name == name)
        {
            let names: Vec<&str> = scene.materials.iter().map(|m| m.name.as_str()).collect();
            return Err(SceneError::invalid(
                at("material"),
                format!("{name:?}"),
                format!("one of the scene's materials: {}", names.join(", ")),
            ));
        }
        for (k, model) in block.initial().iter().enumerate() {
            let prefix = format!("blocks[{i}].initial[{k}]");
            if let Some(v) = model.0.get::<Uniform>() {
                finite_vec(&format!("{prefix}.Uniform"), &v.0, dim)?;
            }
            model_check(prefix, &model.0)?;
        }
        for (name, value) in block.fields() {
            let values = value.components();
            if values.is_empty() || values.iter().any(|x| !x.is_finite()) {
                return Err(SceneError::invalid(
                    at(&format!("fields.{name}")),
                    format!("{values:?}"),
                    "a finite number (scalar field) or one finite number per dimension (vector field)",
                ));
            }
        }
        match block {
            Block::Box { min, max, .. } => ordered_box(&format!("blocks[{i}]"), min, max, dim)?,
            Block::Sphere { center, radius, .. } => {
                finite_vec(&at("center"), center, dim)?;
                positive(&at("radius"), *radius)?;
            }
            Block::Cylinder {
                base,
                radius,
                height,
                ..
            } => {
                if dim != 3 {
                    return Err(SceneError::invalid(
                        format!("blocks[{i}]"),
                        "Cylinder",
                        "a 3D scene (use Box in 2D)",
                    ));
                }
                finite_vec(&at("base"), base, dim)?;
                positive(&at("radius"), *radius)?;
                positive(&at("height"), *height)?;
            }
            Block::Particles { .. } => {}
        }
        let (min, max) = block.bounds(dim, scene.base())?;
        for a in 0..dim {
            let tol = 1e-9 * (scene.tank.max[a] - scene.tank.min[a]);
            if min[a] < scene.tank.min[a] - tol || max[a] > scene.tank.max[a] + tol {
                return Err(SceneError::invalid(
                    format!("blocks[{i}]"),
                    format!("extending from {min:?} to {max:?}"),
                    format!(
                        "a fluid block inside the tank, from {:?} to {:?}",
                        scene.tank.min, scene.tank.max
                    ),
                ));
            }
        }
    }
    let fluid: Vec<(Vec<f64>, Vec<f64>)> = scene
        .blocks
        .iter()
        .map(|b| b.bounds(dim, scene.base()))
        .collect::<Result<_, _>>()?;
    // Along a periodic axis the tank's extent is the period: a wall beyond it would sit on
    // both sides of the seam at once (and its particles pile into the seam's cells).
    let periodic: Vec<usize> = scene.tank.periodic.iter().map(|a| a.index()).collect();
    let across_seam = |j: usize, what: String, lo: f64, hi: f64, a: usize| {
        let (pmin, pmax) = (scene.tank.min[a], scene.tank.max[a]);
        let tol = 1e-9 * (pmax - pmin);
        (lo < pmin - tol || hi > pmax + tol).then(|| {
            SceneError::invalid(
                format!("walls[{j}]"),
                format!("{what}, extending from {lo} to {hi} m along the periodic axis {}", ["x", "y", "z"][a]),
                format!(
                    "a wall within the period {pmin} to {pmax} m of that axis (the tank's extent along it): a wall across the seam is on both of its sides"
                ),
            )
        })
    };
    for (j, wall) in scene.walls.iter().enumerate() {
        let at = |f: &str| format!("walls[{j}].{f}");
        match wall {
            WallSolid::Box { min, max, .. } => {
                ordered_box(&format!("walls[{j}]"), min, max, dim)?;
                for &a in &periodic {
                    if let Some(e) =
                        across_seam(j, format!("Box from {min:?} to {max:?}"), min[a], max[a], a)
                    {
                        return Err(e);
                    }
                }
                for (i, (lo, hi)) in fluid.iter().enumerate() {
                    let tol = 1e-9 * scene.resolution.dx;
                    if (0..dim).all(|a| lo[a] < max[a] - tol && hi[a] > min[a] + tol) {
                        return Err(SceneError::invalid(
                            format!("walls[{j}]"),
                            format!("Box from {min:?} to {max:?}"),
                            format!(
                                "a wall that does not overlap the fluid of blocks[{i}] (from {lo:?} to {hi:?})"
                            ),
                        ));
                    }
                }
            }
            WallSolid::Plane { point, normal, .. } => {
                finite_vec(&at("point"), point, dim)?;
                finite_vec(&at("normal"), normal, dim)?;
                let len = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
                if len == 0.0 {
                    return Err(SceneError::invalid(
                        at("normal"),
                        format!("{normal:?}"),
                        "a nonzero normal",
                    ));
                }
                if let Some(&a) = periodic.iter().find(|&&a| normal[a] != 0.0) {
                    return Err(SceneError::invalid(
                        at("normal"),
                        format!("{normal:?}"),
                        format!(
                            "a normal across the periodic axis {} (its component along it 0): a plane tilted to a periodic axis meets the seam (period {} to {} m)",
                            ["x", "y", "z"][a],
                            scene.tank.min[a],
                            scene.tank.max[a]
                        ),
                    ));
                }
                for (i, (lo, hi)) in fluid.iter().enumerate() {
                    // The block's corner deepest behind the plane.
                    let depth: f64 = (0..dim)
                        .map(|a| {
                            let x = if normal[a] > 0.0 { lo[a] } else { hi[a] };
                            (x - point[a]) * normal[a] / len
                        })
                        .sum();
                    if depth < -1e-9 * scene.resolution.dx {
                        return Err(SceneError::invalid(
                            format!("walls[{j}]"),
                            format!("Plane through {point:?} with normal {normal:?}"),
                            format!(
                                "a wall with the fluid of blocks[{i}] on its normal side (a corner is {:.3} m behind it)",
                                -depth
                            ),
                        ));
                    }
                }
            }
            WallSolid::Particles { file, .. } => {
                let points = crate::geometry::read_particle_file(&scene.base().join(file), dim)?;
                for &a in &periodic {
                    let (lo, hi) = points
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                            (lo.min(p[a]), hi.max(p[a]))
                        });
                    if let Some(e) = points
                        .first()
                        .and_then(|_| across_seam(j, format!("Particles from {file:?}"), lo, hi, a))
                    {
                        return Err(e);
                    }
                }
            }
        }
    }
    for (j, wall) in scene.walls.iter().enumerate() {
        if let Some(motion) = wall.motion() {
            let prefix = format!("walls[{j}].motion");
            for v in [
                motion.0.get::<Sliding>().map(|m| &m.0),
                motion.0.get::<Translating>().map(|m| &m.0),
                motion.0.get::<Sinusoidal>().map(|m| &m.amplitude),
            ]
            .into_iter()
            .flatten()
            {
                finite_vec(&format!("{prefix}.{}", motion.0.name()), v, dim)?;
            }
            model_check(prefix, &motion.0)?;
        }
    }
    let estimate: f64 = scene
        .blocks
        .iter()
        .map(|b| b.estimate_count(scene.resolution.dx, dim, scene.base()))
        .sum::<Result<f64, _>>()?;
    let (cap, why) = scene.limits.particle_cap(dim);
    if estimate > cap as f64 {
        return Err(SceneError::invalid(
            "blocks",
            format!(
                "up to {estimate:.3e} fluid particles at dx = {}",
                scene.resolution.dx
            ),
            format!("at most {cap} particles ({why})"),
        ));
    }
    // Building walls visits every lattice point of the tank's box and of each wall box: bound
    // that work too (a tank 1e300 m wide would never finish).
    let dx = scene.resolution.dx;
    let points = |min: &[f64], max: &[f64]| -> f64 {
        (0..dim)
            .map(|a| ((max[a] - min[a]) / dx + 7.0).max(1.0))
            .product()
    };
    let mut visited = points(&scene.tank.min, &scene.tank.max);
    for wall in &scene.walls {
        if let WallSolid::Box { min, max, .. } = wall {
            visited += points(min, max);
        }
    }
    let budget = 64.0 * cap as f64;
    if visited.is_nan() || visited > budget {
        return Err(SceneError::invalid(
            "tank",
            format!("{visited:.3e} lattice points at dx = {dx} (with the wall boxes)"),
            format!(
                "at most {budget:.3e} (64 times the particle cap, {why}): building the walls visits them all"
            ),
        ));
    }
    if crate::derive::derive(scene)?.fluid_particles == 0 {
        return Err(SceneError::invalid(
            "blocks",
            format!("{} blocks with no fluid particle", scene.blocks.len()),
            format!(
                "at least one fluid particle (a block holds the lattice points (i + 1/2) dx = {} m inside it)",
                scene.resolution.dx
            ),
        ));
    }
    positive("end_time", scene.end_time)?;
    if scene.limits.max_steps == Some(0) {
        return Err(SceneError::invalid(
            "limits.max_steps",
            "0".to_string(),
            "at least 1 step".to_string(),
        ));
    }
    positive("output.interval", scene.output.interval)?;
    if let Some(every) = scene.output.checkpoint {
        positive("output.checkpoint", every)?;
    }
    match scene.time_step {
        TimeStepControl::Adaptive { safety } => {
            if !(safety > 0.0 && safety <= 1.0) {
                return Err(SceneError::invalid(
                    "time_step.Adaptive.safety",
                    safety,
                    "0 < safety <= 1",
                ));
            }
        }
        TimeStepControl::Fixed { dt } => positive("time_step.Fixed.dt", dt)?,
    }
    model_check("density".into(), &scene.density.0)?;
    model_check("equation_of_state".into(), &scene.equation_of_state.0)?;
    if let Some(v) = &scene.viscosity {
        model_check("viscosity".into(), &v.0)?;
    }
    for (i, f) in scene.forces.iter().enumerate() {
        model_check(format!("forces[{i}]"), &f.0)?;
    }
    for (i, b) in scene.boundaries.iter().enumerate() {
        model_check(format!("boundaries[{i}]"), &b.0)?;
    }
    model_check("integrator".into(), &scene.integrator.0)?;
    if let Some(s) = &scene.shifting {
        model_check("shifting".into(), &s.0)?;
    }
    for (i, p) in scene.probes.iter().enumerate() {
        model_check(format!("probes[{i}]"), &p.0)?;
        let mut points: Vec<(&str, &Vec<f64>)> = vec![];
        if let Some(probe) = p.0.get::<PointPressure>() {
            points.push(("at", &probe.at));
        }
        if let Some(probe) = p.0.get::<VelocityLine>() {
            points.extend([("from", &probe.from), ("to", &probe.to)]);
        }
        for (field, at) in points {
            let inside = at.len() == dim
                && (0..dim).all(|a| at[a] >= scene.tank.min[a] && at[a] <= scene.tank.max[a]);
            if !inside {
                return Err(SceneError::invalid(
                    format!("probes[{i}].{field}"),
                    format!("{at:?}"),
                    format!(
                        "a point inside the tank, from {:?} to {:?}",
                        scene.tank.min, scene.tank.max
                    ),
                ));
            }
        }
    }
    for (i, o) in scene.outputs.iter().enumerate() {
        model_check(format!("outputs[{i}]"), &o.0)?;
    }
    Ok(())
}
