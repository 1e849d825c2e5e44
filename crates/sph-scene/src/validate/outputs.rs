//! What a run writes: the output intervals, the probes (their points inside the tank) and the
//! outputs.

use super::*;

/// `output.interval` and `output.checkpoint` > 0.
pub(super) fn intervals(scene: &Scene) -> Result<(), SceneError> {
    positive("output.interval", scene.output.interval)?;
    if let Some(every) = scene.output.checkpoint {
        positive("output.checkpoint", every)?;
    }
    Ok(())
}

/// Each probe and output: valid parameters, points inside the tank.
pub(super) fn probes_and_outputs(scene: &Scene, dim: usize) -> Result<(), SceneError> {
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
