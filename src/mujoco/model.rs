//! A loaded model ([`Model`], MuJoCo's `mjModel`): loading from MJCF text or a binary file,
//! names and sizes, patches of its options, and MuJoCo's errors as [`Error`] values.

use std::ffi::{CStr, CString};
use std::os::raw::c_int;
use std::path::Path;
use std::sync::Once;

use super::sys;
use crate::error::one_line;

/// The MuJoCo version this crate is built for (`mjVERSION_HEADER`).
pub const REQUIRED_VERSION: i32 = 222;

/// Errors reported by the MuJoCo wrapper.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The shared library at run time is not the version the crate was built against.
    #[error("libmujoco reports version {found}, fivebar needs {REQUIRED_VERSION} (install Debian's libmujoco-dev 2.2.2)")]
    Version { found: i32 },
    /// The MJCF text could not be parsed or compiled.
    #[error("MuJoCo could not load the model: {0}")]
    Load(String),
    /// `mju_error` fired inside a MuJoCo call.
    #[error("MuJoCo error in {call}: {message}")]
    Mujoco { call: &'static str, message: String },
    /// The simulation went bad: a warning counter for bad qpos/qvel/qacc/ctrl or a non-finite state.
    #[error("simulation diverged at time {time:.3} s: {what}")]
    Diverged { time: f64, what: String },
    /// The contact list or the constraint rows the model sized (`<size nconmax njmax>`) were
    /// full, so MuJoCo dropped contacts or constraints: the step was not the model's physics.
    #[error("MuJoCo ran out of room at time {time:.3} s: {what}")]
    Full { time: f64, what: String },
    /// A call on a [`super::Data`] after an earlier call on it failed, without a reset in between.
    #[error("MuJoCo data used after an error without a reset")]
    Poisoned,
    /// A name was not found in the model.
    #[error("no {kind} named '{name}' in the model")]
    NotFound { kind: &'static str, name: String },
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Whether MuJoCo ran out of the room the model gives it: a full contact list or constraint
    /// set ([`Error::Full`]), or the stack (MuJoCo's "Stack overflow", in a load or a step).
    pub(crate) fn is_out_of_room(&self) -> bool {
        match self {
            Error::Full { .. } => true,
            Error::Load(m) | Error::Mujoco { message: m, .. } => m.contains("Stack overflow"),
            _ => false,
        }
    }
}

static INIT: Once = Once::new();

/// Install the error/warning handlers and check the library version. Called by every loader;
/// cheap after the first call.
pub fn init() -> Result<()> {
    INIT.call_once(|| {
        // SAFETY: sets two global function pointers to functions defined in the shim; done once,
        // before any other MuJoCo call made through this module.
        unsafe { sys::fb_install_handlers() };
    });
    let found = version();
    if found != REQUIRED_VERSION {
        return Err(Error::Version { found });
    }
    Ok(())
}

/// `mj_version()` of the loaded shared library (222 for 2.2.2).
pub fn version() -> i32 {
    // SAFETY: mj_version takes no arguments and only returns a constant.
    unsafe { sys::mj_version() }
}

fn last_error() -> String {
    // SAFETY: the shim returns a pointer to a NUL-terminated thread-local buffer.
    unsafe { CStr::from_ptr(sys::fb_last_error()) }
        .to_string_lossy()
        .trim()
        .to_string()
}

pub(super) fn last_warning() -> String {
    // SAFETY: the shim returns a pointer to a NUL-terminated thread-local buffer.
    unsafe { CStr::from_ptr(sys::fb_last_warning()) }
        .to_string_lossy()
        .trim()
        .to_string()
}

pub(super) fn clear_messages() {
    // SAFETY: resets thread-local buffers of the shim.
    unsafe { sys::fb_clear_messages() };
}

pub(super) fn guard(call: &'static str, rc: c_int) -> Result<()> {
    if rc == 0 {
        Ok(())
    } else {
        Err(Error::Mujoco {
            call,
            message: last_error(),
        })
    }
}

/// Object types used for name lookups.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjType {
    Body,
    Joint,
    Geom,
    Site,
    Actuator,
    Equality,
}

impl ObjType {
    pub(super) fn raw(self) -> c_int {
        (match self {
            ObjType::Body => sys::mjtObj__mjOBJ_BODY,
            ObjType::Joint => sys::mjtObj__mjOBJ_JOINT,
            ObjType::Geom => sys::mjtObj__mjOBJ_GEOM,
            ObjType::Site => sys::mjtObj__mjOBJ_SITE,
            ObjType::Actuator => sys::mjtObj__mjOBJ_ACTUATOR,
            ObjType::Equality => sys::mjtObj__mjOBJ_EQUALITY,
        }) as c_int
    }

    fn label(self) -> &'static str {
        match self {
            ObjType::Body => "body",
            ObjType::Joint => "joint",
            ObjType::Geom => "geom",
            ObjType::Site => "site",
            ObjType::Actuator => "actuator",
            ObjType::Equality => "equality",
        }
    }
}

/// A compiled MuJoCo model (`mjModel`). Immutable once built.
pub struct Model {
    pub(super) ptr: *mut sys::mjModel,
}

// SAFETY: after construction the mjModel is never mutated through this handle (all methods take
// &self and MuJoCo's step functions take `const mjModel*`), so sharing it between threads is sound.
unsafe impl Send for Model {}
// SAFETY: see above; concurrent reads of an immutable mjModel are what MuJoCo supports.
unsafe impl Sync for Model {}

impl Drop for Model {
    fn drop(&mut self) {
        // SAFETY: ptr came from mj_loadXML/mj_loadModel and is freed exactly once here.
        unsafe { sys::mj_deleteModel(self.ptr) };
    }
}

/// An in-memory file system for the loaders (`mjVFS`, about 2 MB on the heap).
struct Vfs(*mut sys::mjVFS);

impl Drop for Vfs {
    fn drop(&mut self) {
        // SAFETY: the pointer came from fb_vfs_new and is freed exactly once.
        unsafe { sys::fb_vfs_free(self.0) };
    }
}

thread_local! {
    /// The calling thread's [`Vfs`], made on its first load and freed with the thread. One per
    /// load would cost more than the load: `mj_defaultVFS` and `mj_deleteVFS` each go over all
    /// 2 MB (80 M of the 20 random candidates' 794 M instructions, docs/performance.md).
    static THREAD_VFS: std::cell::RefCell<Option<Vfs>> = const { std::cell::RefCell::new(None) };
}

/// Run `load` with this thread's VFS (empty before and after each load).
fn with_vfs<T>(load: impl FnOnce(*mut sys::mjVFS) -> T) -> Result<T> {
    THREAD_VFS.with(|cell| {
        let mut slot = cell.borrow_mut();
        let vfs = match &*slot {
            Some(v) => v.0,
            None => {
                // SAFETY: plain allocation; NULL (with the message) when out of memory.
                let ptr = unsafe { sys::fb_vfs_new() };
                if ptr.is_null() {
                    return Err(Error::Load(one_line(&last_error())));
                }
                *slot = Some(Vfs(ptr));
                ptr
            }
        };
        Ok(load(vfs))
    })
}

/// Options written into a freshly loaded model before it is frozen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOverrides {
    /// `opt.iterations`.
    pub iterations: i32,
    /// `opt.tolerance`.
    pub tolerance: f64,
}

/// Edits applied to a model between loading and freezing it (the model is immutable afterwards).
#[derive(Debug, Clone, Default)]
pub struct ModelPatch {
    /// Solver options to set.
    pub solver: Option<SolverOverrides>,
    /// `(equality id, index, value)` writes into `eq_data`.
    pub eq_data: Vec<(usize, usize, f64)>,
}

impl Model {
    /// Compile a model from MJCF text held in memory (through MuJoCo's VFS; no file is written).
    pub fn from_xml_str(xml: &str) -> Result<Model> {
        Self::from_xml_str_patched(xml, &ModelPatch::default())
    }

    /// Compile MJCF text, then apply `patch` before the model becomes immutable.
    pub(crate) fn from_xml_str_patched(xml: &str, patch: &ModelPatch) -> Result<Model> {
        init()?;
        clear_messages();
        let len =
            c_int::try_from(xml.len()).map_err(|_| Error::Load("MJCF text too large".into()))?;
        let mut err = vec![0u8; 1024];
        let mut ptr: *mut sys::mjModel = std::ptr::null_mut();
        // SAFETY: vfs is this thread's valid, empty VFS; xml points to len readable bytes; err
        // is a writable buffer of the given size; the shim copies the text into the VFS, takes
        // it out after the load and never retains our pointers.
        let rc = with_vfs(|vfs| unsafe {
            sys::fb_load_xml_string(
                vfs,
                xml.as_ptr().cast(),
                len,
                &mut ptr,
                err.as_mut_ptr().cast(),
                err.len() as c_int,
            )
        })?;
        if rc != 0 || ptr.is_null() {
            let text = CStr::from_bytes_until_nul(&err)
                .map(|c| c.to_string_lossy().trim().to_string())
                .unwrap_or_default();
            let msg = if text.is_empty() { last_error() } else { text };
            return Err(Error::Load(one_line(&msg)));
        }
        let mut model = Model { ptr };
        model.apply(patch)?;
        Ok(model)
    }

    /// Load a compiled `.mjb` model from bytes.
    pub fn from_mjb_bytes(bytes: &[u8]) -> Result<Model> {
        init()?;
        clear_messages();
        let len = c_int::try_from(bytes.len()).map_err(|_| Error::Load("MJB too large".into()))?;
        let mut ptr: *mut sys::mjModel = std::ptr::null_mut();
        // SAFETY: vfs is this thread's valid, empty VFS; bytes points to len readable bytes,
        // copied by the shim into the VFS and taken out after the load.
        let rc = with_vfs(|vfs| unsafe {
            sys::fb_load_mjb_buffer(vfs, bytes.as_ptr().cast(), len, &mut ptr)
        })?;
        if rc != 0 || ptr.is_null() {
            return Err(Error::Load(one_line(&last_error())));
        }
        Ok(Model { ptr })
    }

    fn apply(&mut self, patch: &ModelPatch) -> Result<()> {
        // SAFETY: self.ptr is a valid, exclusively owned mjModel (we hold &mut self before it is
        // shared); the writes below are to plain fields and to eq_data inside its allocated range.
        unsafe {
            let m = &mut *self.ptr;
            if let Some(s) = patch.solver {
                m.opt.iterations = s.iterations;
                m.opt.tolerance = s.tolerance;
            }
            let neq = m.neq as usize;
            let stride = sys::mjNEQDATA as usize;
            for &(id, idx, value) in &patch.eq_data {
                if id >= neq || idx >= stride {
                    return Err(Error::NotFound {
                        kind: "equality",
                        name: format!("id {id} index {idx}"),
                    });
                }
                *m.eq_data.add(id * stride + idx) = value;
            }
        }
        Ok(())
    }

    pub(super) fn raw(&self) -> &sys::mjModel {
        // SAFETY: ptr is valid for the lifetime of self and never mutated after construction.
        unsafe { &*self.ptr }
    }

    /// Number of generalized coordinates.
    pub(crate) fn nq(&self) -> usize {
        self.raw().nq as usize
    }
    /// Number of degrees of freedom.
    pub(crate) fn nv(&self) -> usize {
        self.raw().nv as usize
    }
    /// Number of actuators.
    pub(crate) fn nu(&self) -> usize {
        self.raw().nu as usize
    }
    /// Number of bodies (world included).
    pub(crate) fn nbody(&self) -> usize {
        self.raw().nbody as usize
    }
    /// Number of equality constraints.
    pub(crate) fn neq(&self) -> usize {
        self.raw().neq as usize
    }
    /// Size of an `mjData`'s stack in mjtNums (`<size nstack>`).
    pub(crate) fn nstack(&self) -> usize {
        self.raw().nstack as usize
    }
    /// Rows available in the constraint Jacobian (`<size njmax>`).
    pub(crate) fn njmax(&self) -> usize {
        self.raw().njmax as usize
    }
    /// Contacts available in the contact list (`<size nconmax>`).
    pub(crate) fn nconmax(&self) -> usize {
        self.raw().nconmax as usize
    }
    /// Simulation time step \[s\].
    pub(crate) fn timestep(&self) -> f64 {
        self.raw().opt.timestep
    }
    /// Solver iteration cap.
    pub fn solver_iterations(&self) -> i32 {
        self.raw().opt.iterations
    }
    /// Solver tolerance.
    pub fn solver_tolerance(&self) -> f64 {
        self.raw().opt.tolerance
    }
    /// Gravitational acceleration (world x, y, z) [m/s²].
    pub(crate) fn gravity(&self) -> [f64; 3] {
        self.raw().opt.gravity
    }
    /// Number of keyframes.
    pub fn nkey(&self) -> usize {
        self.raw().nkey as usize
    }
    /// `qpos` of keyframe `key` (nq values).
    pub fn key_qpos(&self, key: usize) -> &[f64] {
        let nq = self.nq();
        let all = self.slice_f64(self.raw().key_qpos, self.nkey() * nq);
        &all[key * nq..(key + 1) * nq]
    }
    /// True if the integrator is RK4 (which the step1/controller/step2 split does not support).
    pub(crate) fn is_rk4(&self) -> bool {
        self.raw().opt.integrator == sys::mjtIntegrator__mjINT_RK4 as c_int
    }

    /// Id of a named object.
    pub(crate) fn id(&self, kind: ObjType, name: &str) -> Result<usize> {
        let c = CString::new(name).map_err(|_| Error::NotFound {
            kind: kind.label(),
            name: name.to_string(),
        })?;
        // SAFETY: the model is valid and c is NUL-terminated.
        let id = unsafe { sys::mj_name2id(self.ptr, kind.raw(), c.as_ptr()) };
        if id < 0 {
            return Err(Error::NotFound {
                kind: kind.label(),
                name: name.to_string(),
            });
        }
        Ok(id as usize)
    }

    /// qpos address of a joint.
    pub(crate) fn joint_qpos_adr(&self, joint: usize) -> usize {
        self.slice_i32(self.raw().jnt_qposadr, self.raw().njnt as usize)[joint] as usize
    }
    /// dof address of a joint.
    pub(crate) fn joint_dof_adr(&self, joint: usize) -> usize {
        self.slice_i32(self.raw().jnt_dofadr, self.raw().njnt as usize)[joint] as usize
    }

    /// `eq_data` of equality `id` (mjNEQDATA values).
    pub fn eq_data(&self, id: usize) -> &[f64] {
        let stride = sys::mjNEQDATA as usize;
        let all = self.slice_f64(self.raw().eq_data, self.neq() * stride);
        &all[id * stride..(id + 1) * stride]
    }
    /// Armature (inertia added to the dof) of every degree of freedom [kg·m² for a hinge].
    pub(crate) fn dof_armature(&self) -> &[f64] {
        self.slice_f64(self.raw().dof_armature, self.nv())
    }
    /// Body masses \[kg\].
    pub(crate) fn body_mass(&self) -> &[f64] {
        self.slice_f64(self.raw().body_mass, self.nbody())
    }
    /// Body diagonal inertias in the body's principal frame, 3 per body [kg·m²].
    pub fn body_inertia(&self) -> &[f64] {
        self.slice_f64(self.raw().body_inertia, 3 * self.nbody())
    }
    /// Body centre-of-mass offsets in the body frame, 3 per body \[m\].
    pub fn body_ipos(&self) -> &[f64] {
        self.slice_f64(self.raw().body_ipos, 3 * self.nbody())
    }
    /// Actuator control ranges, 2 per actuator [N·m].
    pub fn actuator_ctrlrange(&self) -> &[f64] {
        self.slice_f64(self.raw().actuator_ctrlrange, 2 * self.nu())
    }
    /// Number of geoms.
    pub fn ngeom(&self) -> usize {
        self.raw().ngeom as usize
    }
    /// Number of sites.
    #[cfg(test)]
    pub(crate) fn nsite(&self) -> usize {
        self.raw().nsite as usize
    }

    fn slice_f64(&self, p: *const f64, n: usize) -> &[f64] {
        if n == 0 || p.is_null() {
            return &[];
        }
        // SAFETY: p is a model array of n elements (lengths come from the model's own sizes) that
        // lives as long as the model.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
    fn slice_i32(&self, p: *const c_int, n: usize) -> &[i32] {
        if n == 0 || p.is_null() {
            return &[];
        }
        // SAFETY: as slice_f64.
        unsafe { std::slice::from_raw_parts(p, n) }
    }

    /// Write the compiled model as an `.mjb` file: the exact model that is simulated, patches
    /// included. Written to a temporary sibling and renamed into place, so a failed save leaves
    /// nothing behind.
    pub fn save_mjb(&self, path: &Path) -> Result<()> {
        let io = |source| Error::Io {
            path: path.display().to_string(),
            source,
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        let c = CString::new(tmp.as_os_str().as_encoded_bytes()).map_err(|_| Error::Io {
            path: path.display().to_string(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "NUL in path"),
        })?;
        clear_messages();
        // SAFETY: valid model pointer and NUL-terminated file name.
        let rc = unsafe { sys::fb_save_model_file(self.ptr, c.as_ptr()) };
        let saved = guard("mj_saveModel", rc).and_then(|()| {
            // mj_saveModel reports a failed fopen only as a warning: check the file exists, and
            // give MuJoCo's warning as the cause if it does not.
            std::fs::metadata(&tmp).map(|_| ()).map_err(|e| {
                let warning = last_warning();
                if warning.is_empty() {
                    io(e)
                } else {
                    io(std::io::Error::new(e.kind(), one_line(&warning)))
                }
            })
        });
        match saved.and_then(|()| std::fs::rename(&tmp, path).map_err(io)) {
            Ok(()) => Ok(()),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(e)
            }
        }
    }

    /// The compiled model serialised as `.mjb` bytes (through a temporary file, see
    /// [`Model::save_mjb`]).
    pub fn to_mjb_bytes(&self) -> Result<Vec<u8>> {
        let dir = std::env::temp_dir();
        let path = dir.join(format!(
            "fivebar-{}-{:?}.mjb",
            std::process::id(),
            std::thread::current().id()
        ));
        self.save_mjb(&path)?;
        let bytes = std::fs::read(&path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        });
        let _ = std::fs::remove_file(&path);
        bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mujoco::Data;

    const PENDULUM: &str = r#"<mujoco>
      <option timestep="0.002"/>
      <worldbody>
        <body name="b" pos="0 0 1">
          <joint name="j" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1"/>
          <site name="tip" pos="0.3 0 0"/>
        </body>
      </worldbody>
      <actuator><motor name="m" joint="j" ctrllimited="true" ctrlrange="-1 1"/></actuator>
    </mujoco>"#;

    #[test]
    fn version_is_222() {
        init().unwrap();
        assert_eq!(version(), 222);
    }

    #[test]
    fn malformed_xml_is_an_error_and_the_process_goes_on() {
        let err = Model::from_xml_str("<mujoco><worldbody><body></mujoco>")
            .err()
            .unwrap();
        assert!(matches!(err, Error::Load(_)), "{err}");
        // A second, valid load still works afterwards.
        let m = Model::from_xml_str(PENDULUM).unwrap();
        assert_eq!(m.nq(), 1);
    }

    #[test]
    fn unknown_names_are_errors() {
        let m = Model::from_xml_str(PENDULUM).unwrap();
        assert_eq!(m.id(ObjType::Site, "tip").unwrap(), 0);
        assert!(matches!(
            m.id(ObjType::Site, "nope"),
            Err(Error::NotFound { .. })
        ));
    }

    #[test]
    fn step_and_jacobian() {
        let m = Model::from_xml_str(PENDULUM).unwrap();
        let mut d = Data::new(&m).unwrap();
        d.forward().unwrap();
        let mut jac = vec![0.0; 3];
        d.jac_site(0, &mut jac).unwrap();
        // Hinge about +y at the body origin; tip at +0.3 x: d(tip)/dq = y × r = (0,1,0)×(0.3,0,0).
        assert!(
            (jac[0] - 0.0).abs() < 1e-12 && (jac[2] + 0.3).abs() < 1e-12,
            "{jac:?}"
        );
        for _ in 0..100 {
            d.step().unwrap();
        }
        assert!((d.time() - 0.2).abs() < 1e-9);
        assert!(d.qpos()[0].abs() > 1e-3, "the pendulum falls under gravity");
    }

    #[test]
    fn nan_state_is_reported_as_divergence() {
        let m = Model::from_xml_str(PENDULUM).unwrap();
        let mut d = Data::new(&m).unwrap();
        d.qvel_mut()[0] = f64::NAN;
        let err = d.step().err().unwrap();
        assert!(matches!(err, Error::Diverged { .. }), "{err}");
    }

    #[test]
    fn data_is_poisoned_after_an_error_until_reset() {
        let m = Model::from_xml_str(PENDULUM).unwrap();
        let mut d = Data::new(&m).unwrap();
        d.qvel_mut()[0] = f64::NAN;
        let err = d.step().unwrap_err();
        // MuJoCo's own warning text names what went bad.
        assert!(err.to_string().contains("bad qvel (MuJoCo: "), "{err}");
        assert!(d.is_poisoned());
        assert!(matches!(d.step(), Err(Error::Poisoned)));
        assert!(matches!(d.forward(), Err(Error::Poisoned)));
        d.reset();
        assert!(!d.is_poisoned());
        d.step().unwrap();
        assert!(d.time() > 0.0);
    }

    #[test]
    fn mjb_round_trip_keeps_patched_eq_data() {
        let xml = r#"<mujoco><worldbody>
          <body name="a"><joint type="hinge" axis="0 1 0"/><geom size="0.1" mass="1"/></body>
          <body name="b" pos="1 0 0"><joint type="hinge" axis="0 1 0"/><geom size="0.1" mass="1"/></body>
          </worldbody><equality><connect body1="a" body2="b" anchor="0.5 0 0"/></equality></mujoco>"#;
        let patch = ModelPatch {
            solver: Some(SolverOverrides {
                iterations: 500,
                tolerance: 1e-10,
            }),
            eq_data: vec![(0, 3, 0.25)],
        };
        let m = Model::from_xml_str_patched(xml, &patch).unwrap();
        let bytes = m.to_mjb_bytes().unwrap();
        let back = Model::from_mjb_bytes(&bytes).unwrap();
        assert_eq!(back.eq_data(0), m.eq_data(0));
        assert_eq!(back.eq_data(0)[3], 0.25);
        assert_eq!(back.solver_iterations(), 500);
    }
}
