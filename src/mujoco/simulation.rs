//! The simulation state of a loaded model ([`Data`], MuJoCo's `mjData`): stepping, the forward
//! pass, contacts, Jacobians and the energies, each call checked for MuJoCo's errors and
//! warnings.

use std::os::raw::c_int;

use super::model::{clear_messages, guard, last_warning, Error, Model, Result};
use super::sys;
use crate::error::one_line;

/// One contact of the current contact list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// First geom id.
    pub geom1: usize,
    /// Second geom id.
    pub geom2: usize,
    /// Signed distance \[m\] (negative: penetration).
    pub dist: f64,
}

/// Simulation state (`mjData`) of one model. `Send`, not `Sync`.
pub struct Data<'m> {
    model: &'m Model,
    ptr: *mut sys::mjData,
    warnings_seen: [i32; sys::mjtWarning__mjNWARNING as usize],
    /// Set when a call returned an error; cleared by [`Data::reset`].
    poisoned: std::cell::Cell<bool>,
    /// Whether the data is in the state `mj_makeData` or `mj_resetData` left it (nothing has
    /// been stepped, computed or written since), so that a reset has nothing to do. Every
    /// method that passes the mjData to MuJoCo or hands out a mutable view of it clears it.
    fresh: std::cell::Cell<bool>,
}

// SAFETY: an mjData is plain memory owned by this handle; moving it to another thread is fine.
// It is not Sync: stepping mutates it.
unsafe impl Send for Data<'_> {}

impl Drop for Data<'_> {
    fn drop(&mut self) {
        // SAFETY: ptr came from mj_makeData and is freed exactly once.
        unsafe { sys::mj_deleteData(self.ptr) };
    }
}

impl<'m> Data<'m> {
    /// Allocate data for `model`, in the model's reference state (qpos0, zero velocity).
    pub(crate) fn new(model: &'m Model) -> Result<Data<'m>> {
        let mut ptr: *mut sys::mjData = std::ptr::null_mut();
        // SAFETY: valid model; the shim writes the new pointer into ptr.
        let rc = unsafe { sys::fb_make_data(model.ptr, &mut ptr) };
        guard("mj_makeData", rc)?;
        Ok(Data {
            model,
            ptr,
            warnings_seen: [0; sys::mjtWarning__mjNWARNING as usize],
            poisoned: std::cell::Cell::new(false),
            fresh: std::cell::Cell::new(true),
        })
    }

    /// The model this data belongs to.
    pub(crate) fn model(&self) -> &'m Model {
        self.model
    }

    fn raw(&self) -> &sys::mjData {
        // SAFETY: ptr is valid for the lifetime of self.
        unsafe { &*self.ptr }
    }

    /// Reset to the reference state (`mj_resetData`); also clears the poisoned state and the
    /// warnings captured on this thread.
    /// Fresh data (made, or reset, and not touched since) is not reset again: `mj_makeData` ends
    /// with `mj_resetData`, so the state is the same, and the reset (which zeroes the whole
    /// stack) is a tenth of a candidate's instructions.
    pub fn reset(&mut self) {
        if !self.fresh.get() {
            // SAFETY: valid model and data of that model.
            unsafe { sys::mj_resetData(self.model.ptr, self.ptr) };
            self.fresh.set(true);
        }
        self.warnings_seen = [0; sys::mjtWarning__mjNWARNING as usize];
        self.poisoned.set(false);
        clear_messages();
    }

    /// The most of the stack used since the data was made or reset, in mjtNums.
    pub(crate) fn maxuse_stack(&self) -> usize {
        self.raw().maxuse_stack as usize
    }
    /// The most constraint rows used since the data was made or reset.
    pub(crate) fn maxuse_efc(&self) -> usize {
        self.raw().maxuse_efc as usize
    }
    /// The most contacts used since the data was made or reset.
    pub(crate) fn maxuse_con(&self) -> usize {
        self.raw().maxuse_con as usize
    }

    /// Whether an earlier call failed (every call fails until [`Data::reset`]).
    pub fn is_poisoned(&self) -> bool {
        self.poisoned.get()
    }

    /// Run `call` (which passes the mjData to MuJoCo) unless poisoned; poison on its error.
    /// The data is no longer fresh.
    fn checked<T>(&self, call: impl FnOnce() -> Result<T>) -> Result<T> {
        self.fresh.set(false);
        if self.poisoned.get() {
            return Err(Error::Poisoned);
        }
        let r = call();
        if r.is_err() {
            self.poisoned.set(true);
        }
        r
    }

    /// Full step: `mj_step`.
    pub(crate) fn step(&mut self) -> Result<()> {
        self.fresh.set(false);
        if self.poisoned.get() {
            return Err(Error::Poisoned);
        }
        // SAFETY: valid model/data pair; errors come back through the shim's guard.
        let rc = unsafe { sys::fb_step(self.model.ptr, self.ptr) };
        let r = guard("mj_step", rc).and_then(|()| self.check_divergence());
        self.poisoned.set(r.is_err());
        r
    }

    /// `mj_step` without the divergence check, for benchmarks that measure MuJoCo alone.
    pub(crate) fn step_unchecked(&mut self) -> Result<()> {
        // SAFETY: as step.
        self.checked(|| guard("mj_step", unsafe { sys::fb_step(self.model.ptr, self.ptr) }))
    }

    /// First half of a step (`mj_step1`): positions, velocities, contacts, everything that does
    /// not depend on the control. Set controls between `step1` and `step2`. Not valid for RK4.
    pub fn step1(&mut self) -> Result<()> {
        // SAFETY: as step.
        self.checked(|| {
            guard("mj_step1", unsafe {
                sys::fb_step1(self.model.ptr, self.ptr)
            })
        })
    }

    /// Second half of a step (`mj_step2`).
    pub fn step2(&mut self) -> Result<()> {
        self.fresh.set(false);
        if self.poisoned.get() {
            return Err(Error::Poisoned);
        }
        // SAFETY: as step.
        let rc = unsafe { sys::fb_step2(self.model.ptr, self.ptr) };
        let r = guard("mj_step2", rc).and_then(|()| self.check_divergence());
        self.poisoned.set(r.is_err());
        r
    }

    /// `mj_forward`.
    pub fn forward(&mut self) -> Result<()> {
        // SAFETY: as step.
        self.checked(|| {
            guard("mj_forward", unsafe {
                sys::fb_forward(self.model.ptr, self.ptr)
            })
        })
    }

    /// Report divergence: a new bad-qpos/qvel/qacc/ctrl warning (with MuJoCo's text, e.g. the
    /// dof and the time), or a non-finite state; and a full contact list or constraint rows.
    fn check_divergence(&mut self) -> Result<()> {
        let full = [
            (
                sys::mjtWarning__mjWARN_CONTACTFULL,
                "the contact list (nconmax) is full",
            ),
            (
                sys::mjtWarning__mjWARN_CNSTRFULL,
                "the constraint rows (njmax) are full",
            ),
        ];
        for (w, what) in full {
            if self.new_warning(w) {
                return Err(Error::Full {
                    time: self.time(),
                    what: what.into(),
                });
            }
        }
        let bad = [
            (sys::mjtWarning__mjWARN_BADQPOS, "bad qpos"),
            (sys::mjtWarning__mjWARN_BADQVEL, "bad qvel"),
            (sys::mjtWarning__mjWARN_BADQACC, "bad qacc"),
            (sys::mjtWarning__mjWARN_BADCTRL, "bad ctrl"),
        ];
        for (w, what) in bad {
            if self.new_warning(w) {
                let time = self.time();
                let text = last_warning();
                let what = if text.is_empty() {
                    what.to_string()
                } else {
                    format!("{what} (MuJoCo: {})", one_line(&text))
                };
                return Err(Error::Diverged { time, what });
            }
        }
        if !self.qpos().iter().chain(self.qvel()).all(|v| v.is_finite()) {
            return Err(Error::Diverged {
                time: self.time(),
                what: "non-finite state".into(),
            });
        }
        Ok(())
    }

    /// Whether MuJoCo raised warning `w` since the last look (or the reset); records its count.
    fn new_warning(&mut self, w: sys::mjtWarning_) -> bool {
        let n = self.raw().warning[w as usize].number;
        let new = n > self.warnings_seen[w as usize];
        self.warnings_seen[w as usize] = n;
        new
    }

    /// Simulation time \[s\].
    pub(crate) fn time(&self) -> f64 {
        self.raw().time
    }

    fn slice(&self, p: *const f64, n: usize) -> &[f64] {
        if n == 0 || p.is_null() {
            return &[];
        }
        // SAFETY: p is an mjData array sized from the model, valid while self lives.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
    fn slice_mut(&mut self, p: *mut f64, n: usize) -> &mut [f64] {
        self.fresh.set(false);
        if n == 0 || p.is_null() {
            return &mut [];
        }
        // SAFETY: as slice; &mut self guarantees exclusive access.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }

    /// Generalized positions.
    pub(crate) fn qpos(&self) -> &[f64] {
        self.slice(self.raw().qpos, self.model.nq())
    }
    /// Generalized positions, mutable.
    pub(crate) fn qpos_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.raw().qpos, self.model.nq());
        self.slice_mut(p, n)
    }
    /// Generalized velocities.
    pub(crate) fn qvel(&self) -> &[f64] {
        self.slice(self.raw().qvel, self.model.nv())
    }
    /// Generalized velocities, mutable.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.raw().qvel, self.model.nv());
        self.slice_mut(p, n)
    }
    /// Controls.
    pub fn ctrl(&self) -> &[f64] {
        self.slice(self.raw().ctrl, self.model.nu())
    }
    /// Controls, mutable.
    pub(crate) fn ctrl_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.raw().ctrl, self.model.nu());
        self.slice_mut(p, n)
    }
    /// World position of a site \[m\].
    pub(crate) fn site_xpos(&self, site: usize) -> [f64; 3] {
        let nsite = self.model.raw().nsite as usize;
        let s = self.slice(self.raw().site_xpos, 3 * nsite);
        [s[3 * site], s[3 * site + 1], s[3 * site + 2]]
    }
    /// World position of a body's frame \[m\].
    pub(crate) fn xpos(&self, body: usize) -> [f64; 3] {
        let s = self.slice(self.raw().xpos, 3 * self.model.nbody());
        [s[3 * body], s[3 * body + 1], s[3 * body + 2]]
    }
    /// Centre of mass of the subtree of `body` \[m\] (body 0, the world: the whole model), from the
    /// last forward pass.
    pub(crate) fn subtree_com(&self, body: usize) -> [f64; 3] {
        let s = self.slice(self.raw().subtree_com, 3 * self.model.nbody());
        [s[3 * body], s[3 * body + 1], s[3 * body + 2]]
    }
    /// Linear velocity of the centre of mass of the subtree of `body` [m/s], computed now
    /// (`mj_subtreeVel`) from the velocities of the last forward pass. It writes only
    /// `subtree_linvel` and `subtree_angmom`, which no later step reads.
    pub(crate) fn subtree_linvel(&mut self, body: usize) -> Result<[f64; 3]> {
        // SAFETY: valid model/data pair; mj_subtreeVel writes only subtree_linvel/angmom.
        self.checked(|| {
            guard("mj_subtreeVel", unsafe {
                sys::fb_subtree_vel(self.model.ptr, self.ptr)
            })
        })?;
        let s = self.slice(self.raw().subtree_linvel, 3 * self.model.nbody());
        Ok([s[3 * body], s[3 * body + 1], s[3 * body + 2]])
    }
    /// `M·vec` with the joint-space inertia matrix of the last forward pass (`mj_mulM`); `vec`
    /// must hold nv values.
    pub(crate) fn mul_m(&self, vec: &[f64]) -> Result<Vec<f64>> {
        let nv = self.model.nv();
        assert_eq!(vec.len(), nv, "vec must hold nv values");
        let mut res = vec![0.0; nv];
        self.checked(|| {
            // SAFETY: res and vec hold nv values each, as mj_mulM requires.
            let rc =
                unsafe { sys::fb_mul_m(self.model.ptr, self.ptr, res.as_mut_ptr(), vec.as_ptr()) };
            guard("mj_mulM", rc)
        })?;
        Ok(res)
    }
    /// World position of a body's centre of mass \[m\].
    pub(crate) fn xipos(&self, body: usize) -> [f64; 3] {
        let s = self.slice(self.raw().xipos, 3 * self.model.nbody());
        [s[3 * body], s[3 * body + 1], s[3 * body + 2]]
    }

    /// Translational site Jacobian (3 × nv, row-major) into `jacp`, which must hold 3·nv values.
    pub(crate) fn jac_site(&self, site: usize, jacp: &mut [f64]) -> Result<()> {
        let nv = self.model.nv();
        assert_eq!(jacp.len(), 3 * nv, "jacp must hold 3*nv values");
        let nsite = self.model.raw().nsite as usize;
        if site >= nsite {
            return Err(Error::NotFound {
                kind: "site",
                name: format!("id {site}"),
            });
        }
        self.checked(|| {
            // SAFETY: jacp has 3*nv slots as mj_jacSite requires; jacr may be NULL.
            let rc = unsafe {
                sys::fb_jac_site(
                    self.model.ptr,
                    self.ptr,
                    jacp.as_mut_ptr(),
                    std::ptr::null_mut(),
                    site as c_int,
                )
            };
            guard("mj_jacSite", rc)
        })
    }

    /// Number of contacts in the current contact list.
    pub(crate) fn ncon(&self) -> usize {
        self.raw().ncon.max(0) as usize
    }

    /// Contact `i` of the current contact list.
    pub(crate) fn contact(&self, i: usize) -> Contact {
        assert!(i < self.ncon(), "contact index out of range");
        // SAFETY: i < ncon, and d->contact holds ncon valid entries.
        let c = unsafe { &*self.raw().contact.add(i) };
        Contact {
            geom1: c.geom1 as usize,
            geom2: c.geom2 as usize,
            dist: c.dist,
        }
    }

    /// Contact force of contact `i` in the contact frame: (normal, tangent1, tangent2, torques).
    pub(crate) fn contact_force(&self, i: usize) -> Result<[f64; 6]> {
        assert!(i < self.ncon(), "contact index out of range");
        let mut out = [0.0; 6];
        self.checked(|| {
            // SAFETY: i < ncon; out has the 6 slots mj_contactForce writes.
            let rc = unsafe {
                sys::fb_contact_force(self.model.ptr, self.ptr, i as c_int, out.as_mut_ptr())
            };
            guard("mj_contactForce", rc)
        })?;
        Ok(out)
    }
}
