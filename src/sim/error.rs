//! Why a model cannot be built or an episode cannot run (shared by the files of `sim/` that build
//! and run models; it names none of them).

use crate::design::kinematics::OutOfReach;
use crate::mujoco;

/// Errors while building or running a model.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The start pose cannot be reached.
    #[error("start pose out of reach: {0}")]
    OutOfReach(#[from] OutOfReach),
    /// The model lacks an element the episode needs, or uses RK4.
    #[error("model unsuitable for the episode: {0}")]
    Model(String),
    /// MuJoCo failed or the simulation diverged.
    #[error(transparent)]
    Mujoco(#[from] mujoco::Error),
}

impl SimError {
    /// Whether MuJoCo ran out of the room the model gives it ([`mujoco::Error::is_out_of_room`]).
    pub(crate) fn is_out_of_room(&self) -> bool {
        matches!(self, SimError::Mujoco(e) if e.is_out_of_room())
    }
}
