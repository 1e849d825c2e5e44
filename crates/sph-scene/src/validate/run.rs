//! How the run advances: its end time, step limit and time-step control.

use super::*;

/// `end_time` > 0, `limits.max_steps` >= 1, the time-step control in range.
pub(super) fn check(scene: &Scene) -> Result<(), SceneError> {
    positive("end_time", scene.end_time)?;
    if scene.limits.max_steps == Some(0) {
        return Err(SceneError::invalid(
            "limits.max_steps",
            "0".to_string(),
            "at least 1 step".to_string(),
        ));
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
    Ok(())
}
