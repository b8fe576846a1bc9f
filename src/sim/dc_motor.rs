//! The electrical side of a hip (docs/motors.md): a brushless motor seen as a DC motor (torque
//! constant Kt = back-EMF constant Ke, coil resistance R) behind a gearbox of ratio g and
//! efficiency η, driven from a supply of voltage V with a current limit I_max. Shared by the
//! episode (which clips every control to what the motor can do) and every output (which reports
//! what each step asks of the motor); it names no other file of `sim/`.
//!
//! Per step, with the hip speed ω (rad/s) and the motor speed ω_m = g·ω:
//! * motor current I = τ_m/Kt, terminal voltage V_m = R·I + Ke·ω_m, electrical power
//!   P = V_m·I = I²R + τ_m·ω_m;
//! * the gearbox passes power with efficiency η in the direction it flows: the motor drives the
//!   hip (τ·ω ≥ 0, standstill included) with hip torque τ = η·g·τ_m, and the hip back-drives the
//!   motor (τ·ω < 0) with τ = g·τ_m/η (P_motor shaft = η·P_hip);
//! * what the motor can do: |I| ≤ I_max and −V ≤ V_m ≤ V, i.e. the motor torque within
//!   max(−Kt·I_max, Kt·(−V − Ke·ω_m)/R) … min(Kt·I_max, Kt·(V − Ke·ω_m)/R), in all four
//!   quadrants. Where the two limits do not overlap (the motor turned faster than the supply can
//!   hold back, so that even −V drives more than I_max), the voltage wins: a bridge cannot
//!   stop the back-EMF's current.
//!
//! Left out: the winding inductance (its time constant, L/R ≈ 0.1–1 ms for these motors, is at
//! most the 1 ms control period), the temperature of the coil (a robustness uncertainty), the
//! driver's current loop (taken as ideal within the limits) and its losses.

use serde::{Deserialize, Serialize};

/// Relative margin under which a voltage counts as at the supply's (rounding of the clip).
pub(crate) const AT_LIMIT: f64 = 1e-9;

/// Relative margin within which a motor torque counts as within its limit (rounding).
const CLIP_SLACK: f64 = 1e-12;

/// How the episode drives the hips.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Drive {
    /// The published pipeline: an ideal torque source limited to η·τmax at any speed.
    #[default]
    Ideal,
    /// The DC-motor model: each control clipped to the current limit and the voltage envelope
    /// at the hip's speed ([`DcMotor::clip`]).
    DcMotor,
}

/// One hip's motor and gearbox, as the episode drives them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DcMotor {
    /// Torque constant Kt = Ke = 60/(2π·kv) [N·m/A = V·s/rad].
    pub kt: f64,
    /// Coil resistance R \[Ω\].
    pub resistance_ohm: f64,
    /// Supply voltage V \[V\].
    pub supply_v: f64,
    /// Current limit I_max \[A\].
    pub current_limit_a: f64,
    /// Gear ratio g (raw).
    pub gear_ratio: f64,
    /// Gearbox efficiency η.
    pub efficiency: f64,
}

/// What the motor gives for an asked hip torque ([`DcMotor::clip`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clip {
    /// The hip torque it gives [N·m].
    pub tau: f64,
    /// Whether the voltage limited it.
    pub by_voltage: bool,
    /// Whether the hip turns beyond the motor's reach ([`DcMotor::overdriven`]).
    pub overdriven: bool,
}

/// What one step asks of a motor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MotorStep {
    /// Motor torque τ_m [N·m].
    pub torque_nm: f64,
    /// Current I \[A\].
    pub current_a: f64,
    /// Terminal voltage V_m \[V\].
    pub voltage_v: f64,
    /// Electrical power V_m·I \[W\] (negative: the motor regenerates).
    pub power_w: f64,
}

impl DcMotor {
    /// The motor of a resolved actuator: its Kt, resistance, supply, current limit, ratio and
    /// efficiency.
    pub fn of(a: &crate::design::ResolvedActuator) -> DcMotor {
        DcMotor {
            kt: a.kt_nm_per_a,
            resistance_ohm: a.resistance_ohm,
            supply_v: a.supply_voltage_v,
            current_limit_a: a.current_limit_a,
            gear_ratio: a.gear_ratio,
            efficiency: a.efficiency,
        }
    }

    /// The motor torque behind the hip torque `tau` at hip speed `omega` (the gearbox's
    /// efficiency in the direction the power flows).
    pub(crate) fn motor_torque(&self, tau: f64, omega: f64) -> f64 {
        let (g, eta) = (self.gear_ratio, self.efficiency);
        if tau * omega >= 0.0 {
            tau / (eta * g)
        } else {
            eta * tau / g
        }
    }

    /// The hip torque of the motor torque `tau_m` at hip speed `omega` (the inverse of
    /// [`DcMotor::motor_torque`]).
    pub(crate) fn hip_torque(&self, tau_m: f64, omega: f64) -> f64 {
        let (g, eta) = (self.gear_ratio, self.efficiency);
        if tau_m * omega >= 0.0 {
            eta * g * tau_m
        } else {
            g * tau_m / eta
        }
    }

    /// What the hip torque `tau` at hip speed `omega` asks of the motor.
    pub(crate) fn step(&self, tau: f64, omega: f64) -> MotorStep {
        let torque_nm = self.motor_torque(tau, omega);
        let current_a = torque_nm / self.kt;
        let voltage_v = self.resistance_ohm * current_a + self.kt * self.gear_ratio * omega;
        MotorStep {
            torque_nm,
            current_a,
            voltage_v,
            power_w: voltage_v * current_a,
        }
    }

    /// The motor torques the voltage allows at hip speed `omega` (from −V to +V) [N·m].
    pub(crate) fn voltage_window(&self, omega: f64) -> (f64, f64) {
        let back_emf = self.kt * self.gear_ratio * omega;
        let k = self.kt / self.resistance_ohm;
        (
            k * (-self.supply_v - back_emf),
            k * (self.supply_v - back_emf),
        )
    }

    /// The motor torques the motor can give at hip speed `omega`: the current limit and the
    /// voltage window, the voltage winning where they do not overlap [N·m].
    pub(crate) fn torque_window(&self, omega: f64) -> (f64, f64) {
        let (vlo, vhi) = self.voltage_window(omega);
        let imax = self.kt * self.current_limit_a;
        let (lo, hi) = (vlo.max(-imax), vhi.min(imax));
        if lo <= hi {
            (lo, hi)
        } else if vhi < -imax {
            (vhi, vhi)
        } else {
            (vlo, vlo)
        }
    }

    /// The hip torque the motor gives for the asked hip torque `tau` at hip speed `omega`.
    pub fn clip(&self, tau: f64, omega: f64) -> Clip {
        let tau_m = self.motor_torque(tau, omega);
        let (lo, hi) = self.torque_window(omega);
        let (vlo, vhi) = self.voltage_window(omega);
        let overdriven = self.overdriven(omega);
        // A torque within rounding of a limit is within it: the reference's torque limit is
        // Kt·I_max·g, and τmax/(η·g)·η can come out one ulp above Kt·I_max.
        let slack = |b: f64| CLIP_SLACK * b.abs();
        if tau_m <= hi + slack(hi) && tau_m >= lo - slack(lo) {
            return Clip {
                tau,
                by_voltage: false,
                overdriven,
            };
        }
        let clipped = tau_m.clamp(lo, hi);
        Clip {
            tau: self.hip_torque(clipped, omega),
            by_voltage: (tau_m > hi && hi == vhi) || (tau_m < lo && lo == vlo),
            overdriven,
        }
    }

    /// Whether the hip speed `omega` is beyond what the model can follow: the back-EMF exceeds
    /// the supply by more than the braking the model can apply holds back,
    /// |Ke·ω_m| > V + η²·R·I_max. Beyond no-load speed a motor must brake (its least braking
    /// torque is the voltage window's bound nearest zero), and the model applies at most the
    /// reference's ctrlrange η·τmax at the hip, which back-driven is η²·Kt·I_max at the motor.
    /// Faster than this, the applied torque would ask more than the supply voltage. Only the
    /// load can turn a motor that fast.
    pub fn overdriven(&self, omega: f64) -> bool {
        (self.kt * self.gear_ratio * omega).abs()
            > self.supply_v
                + self.efficiency * self.efficiency * self.resistance_ohm * self.current_limit_a
    }

    /// Motor speed at no load and the supply voltage, at the hip [rad/s].
    pub(crate) fn no_load_speed(&self) -> f64 {
        self.supply_v / (self.kt * self.gear_ratio)
    }

    /// Whether the voltage `v` is at (or beyond) the supply's.
    pub(crate) fn at_voltage_limit(&self, v: f64) -> bool {
        v.abs() >= self.supply_v * (1.0 - AT_LIMIT)
    }
}

/// The electrical figures of one episode, per side where they are per motor (left, right).
/// The push-off is the window of the mechanical energy (`energy_j`): from the start to takeoff,
/// while the base rises on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Electrical {
    /// Positive electrical energy of the push-off, Σ dt·max(0, P) over both motors \[J\] (1e6 if
    /// no jump, as `energy_j`).
    pub electrical_energy_j: f64,
    /// The same over the whole episode \[J\].
    pub electrical_energy_total_j: f64,
    /// Copper loss of the push-off, Σ dt·I²R over both motors \[J\].
    pub copper_loss_j: f64,
    /// Largest |V_m| asked for over the episode (left, right) \[V\].
    pub voltage_peak_v: [f64; 2],
    /// Largest |I| over the episode \[A\].
    pub current_peak_a: [f64; 2],
    /// RMS current over the push-off \[A\].
    pub current_rms_a: [f64; 2],
    /// Largest |ω| of the hip over the episode [rad/s].
    pub hip_speed_peak_radps: [f64; 2],
    /// Share of the push-off's steps at or beyond the supply voltage [-].
    pub voltage_limited_share: [f64; 2],
    /// Steps of the episode in which the hip turned beyond its motor's reach
    /// ([`DcMotor::overdriven`]).
    pub overdriven_steps: [f64; 2],
    /// The inertia the hip carried as `armature`, its actuator's rotor and gears reflected
    /// through the gear ratio [kg·m²] (0 in the reference's model).
    pub reflected_inertia_kgm2: [f64; 2],
    /// Kinetic energy of that inertia at takeoff, ½·J·ω² with the hip speed of the takeoff
    /// step \[J\]: energy the push-off leaves spinning in rotors and gears (0 without takeoff).
    pub rotor_energy_takeoff_j: [f64; 2],
    /// The largest hip speed as a share of the motor's no-load speed at the hip, V/(Kt·g) [-]
    /// (1: the rotor reaches the speed at which its back-EMF equals the supply).
    pub motor_speed_share: [f64; 2],
    /// Positive electrical energy drawn in the flight, Σ dt·max(0, P) over both motors \[J\]:
    /// what holding the legs in the air costs.
    pub electrical_energy_flight_j: f64,
}

impl Electrical {
    /// The figures of a candidate that was never simulated: the energy's sentinel, zeros.
    pub const NONE: Electrical = Electrical {
        electrical_energy_j: 1e6,
        electrical_energy_total_j: 0.0,
        copper_loss_j: 0.0,
        voltage_peak_v: [0.0; 2],
        current_peak_a: [0.0; 2],
        current_rms_a: [0.0; 2],
        hip_speed_peak_radps: [0.0; 2],
        voltage_limited_share: [0.0; 2],
        overdriven_steps: [0.0; 2],
        reflected_inertia_kgm2: [0.0; 2],
        rotor_energy_takeoff_j: [0.0; 2],
        motor_speed_share: [0.0; 2],
        electrical_energy_flight_j: 0.0,
    };

    /// The CSV columns, in order (per-side figures as `<figure>_left`, `<figure>_right`).
    pub fn csv_columns() -> Vec<String> {
        let mut c = vec![
            "electrical_energy_j".to_string(),
            "electrical_energy_total_j".to_string(),
            "copper_loss_j".to_string(),
            "electrical_energy_flight_j".to_string(),
        ];
        for f in SIDE_FIGURES {
            for side in ["left", "right"] {
                c.push(format!("{f}_{side}"));
            }
        }
        c
    }

    /// The figures in the order of [`Electrical::csv_columns`].
    pub fn values(&self) -> Vec<f64> {
        let mut f = vec![
            self.electrical_energy_j,
            self.electrical_energy_total_j,
            self.copper_loss_j,
            self.electrical_energy_flight_j,
        ];
        for pair in self.side_values() {
            f.extend(pair);
        }
        f
    }

    /// The fields of [`Electrical::csv_columns`] (shortest round-trip decimals).
    pub fn csv_fields(&self) -> Vec<String> {
        self.values().iter().map(f64::to_string).collect()
    }

    fn side_values(&self) -> [[f64; 2]; 9] {
        [
            self.voltage_peak_v,
            self.current_peak_a,
            self.current_rms_a,
            self.hip_speed_peak_radps,
            self.voltage_limited_share,
            self.overdriven_steps,
            self.reflected_inertia_kgm2,
            self.rotor_energy_takeoff_j,
            self.motor_speed_share,
        ]
    }

    /// Why strict physics cannot take the jump as the motors' (a hip overdriven by the load),
    /// if it cannot.
    pub fn verdict(&self) -> Option<String> {
        let side = (0..2).find(|&s| self.overdriven_steps[s] > 0.0)?;
        Some(format!(
            "motor overdriven: the load turned the {} hip faster than its motor's supply can hold \
             back ({} step{}, up to {:.1} rad/s)",
            ["left", "right"][side],
            self.overdriven_steps[side],
            if self.overdriven_steps[side] == 1.0 {
                ""
            } else {
                "s"
            },
            self.hip_speed_peak_radps[side]
        ))
    }
}

/// The per-side figures' names, in the order of [`Electrical`].
const SIDE_FIGURES: [&str; 9] = [
    "voltage_peak_v",
    "current_peak_a",
    "current_rms_a",
    "hip_speed_peak_radps",
    "voltage_limited_share",
    "overdriven_steps",
    "reflected_inertia_kgm2",
    "rotor_energy_takeoff_j",
    "motor_speed_share",
];

/// The electrical bookkeeping of one episode, step by step.
#[derive(Debug, Clone)]
pub(crate) struct Meter {
    inertia: [f64; 2],
    no_load_speed: [f64; 2],
    rotor_energy: [f64; 2],
    energy_flight: f64,
    energy_push_off: f64,
    energy_total: f64,
    copper: f64,
    peak_v: [f64; 2],
    peak_i: [f64; 2],
    peak_w: [f64; 2],
    sum_i2: [f64; 2],
    limited: [usize; 2],
    overdriven: [usize; 2],
    push_off_steps: usize,
}

impl Meter {
    /// The meter of hips driven by `motors` and carrying the reflected inertias `inertia`
    /// [kg·m²].
    pub(crate) fn new(motors: &[DcMotor; 2], inertia: [f64; 2]) -> Meter {
        Meter {
            inertia,
            no_load_speed: motors.map(|m| m.no_load_speed()),
            rotor_energy: [0.0; 2],
            energy_flight: 0.0,
            energy_push_off: 0.0,
            energy_total: 0.0,
            copper: 0.0,
            peak_v: [0.0; 2],
            peak_i: [0.0; 2],
            peak_w: [0.0; 2],
            sum_i2: [0.0; 2],
            limited: [0; 2],
            overdriven: [0; 2],
            push_off_steps: 0,
        }
    }

    /// The robot takes off with the hips turning at `omega` [rad/s]: the kinetic energy their
    /// reflected inertias keep.
    pub(crate) fn takeoff(&mut self, omega: [f64; 2]) {
        self.rotor_energy = [0, 1].map(|s| 0.5 * self.inertia[s] * omega[s] * omega[s]);
    }

    /// Record one control period of length `dt` whose steps asked `steps` of the motors
    /// `motors` at hip speeds `omega`; `push_off` tells whether it belongs to the push-off,
    /// `in_air` whether to the flight.
    pub(crate) fn record(
        &mut self,
        motors: &[DcMotor; 2],
        steps: &[MotorStep; 2],
        omega: [f64; 2],
        dt: f64,
        push_off: bool,
        in_air: bool,
    ) {
        for s in 0..2 {
            let m = &steps[s];
            let positive = dt * m.power_w.max(0.0);
            self.energy_total += positive;
            if in_air {
                self.energy_flight += positive;
            }
            self.peak_v[s] = self.peak_v[s].max(m.voltage_v.abs());
            self.peak_i[s] = self.peak_i[s].max(m.current_a.abs());
            self.peak_w[s] = self.peak_w[s].max(omega[s].abs());
            if motors[s].overdriven(omega[s]) {
                self.overdriven[s] += 1;
            }
            if push_off {
                self.energy_push_off += positive;
                self.copper += dt * m.current_a * m.current_a * motors[s].resistance_ohm;
                self.sum_i2[s] += m.current_a * m.current_a;
                if motors[s].at_voltage_limit(m.voltage_v) {
                    self.limited[s] += 1;
                }
            }
        }
        if push_off {
            self.push_off_steps += 1;
        }
    }

    /// The push-off's positive electrical energy so far \[J\].
    pub(crate) fn push_off_energy(&self) -> f64 {
        self.energy_push_off
    }

    /// The figures, with the push-off's energy as recorded at the end of the jump
    /// (`completed`; else the sentinel 1e6 J, as the mechanical energy).
    pub(crate) fn finish(&self, push_off_energy: Option<f64>) -> Electrical {
        let n = self.push_off_steps.max(1) as f64;
        let per = |a: [f64; 2], f: &dyn Fn(f64) -> f64| [f(a[0]), f(a[1])];
        Electrical {
            electrical_energy_j: push_off_energy.unwrap_or(Electrical::NONE.electrical_energy_j),
            electrical_energy_total_j: self.energy_total,
            copper_loss_j: self.copper,
            voltage_peak_v: self.peak_v,
            current_peak_a: self.peak_i,
            current_rms_a: per(self.sum_i2, &|s| (s / n).sqrt()),
            hip_speed_peak_radps: self.peak_w,
            voltage_limited_share: per(self.limited.map(|c| c as f64), &|c| c / n),
            overdriven_steps: self.overdriven.map(|c| c as f64),
            reflected_inertia_kgm2: self.inertia,
            rotor_energy_takeoff_j: self.rotor_energy,
            motor_speed_share: [0, 1].map(|s| self.peak_w[s] / self.no_load_speed[s]),
            electrical_energy_flight_j: self.energy_flight,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The U10 (kv 100, R 0.1 Ω, 24 V, 36 A) at 6:1 with η 0.95.
    fn u10() -> DcMotor {
        DcMotor {
            kt: 60.0 / (2.0 * std::f64::consts::PI * 100.0),
            resistance_ohm: 0.1,
            supply_v: 24.0,
            current_limit_a: 36.0,
            gear_ratio: 6.0,
            efficiency: 0.95,
        }
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} != {b}");
    }

    #[test]
    fn the_gearbox_loses_power_in_the_direction_it_flows() {
        let m = u10();
        // Motoring: 5.7 N·m at the hip needs 5.7/(0.95·6) = 1 N·m at the motor.
        close(m.motor_torque(5.7, 2.0), 1.0);
        close(m.motor_torque(5.7, 0.0), 1.0);
        // Back-driven: 6 N·m at the hip reaches the motor as 0.95·6/6 = 0.95 N·m.
        close(m.motor_torque(6.0, -2.0), 0.95);
        for (tau, w) in [
            (5.7, 2.0),
            (-3.0, 1.0),
            (4.0, -1.5),
            (-2.0, -3.0),
            (1.0, 0.0),
        ] {
            close(m.hip_torque(m.motor_torque(tau, w), w), tau);
        }
    }

    #[test]
    fn a_step_asks_resistance_times_current_plus_back_emf() {
        let m = u10();
        // kt = 0.0954929658551372 N·m/A; 1 N·m is 10.4719755 A; at 2 rad/s at the hip the
        // motor turns at 12 rad/s: V = 0.1·10.4719755 + 0.0954929659·12 = 2.19313315 V.
        let s = m.step(5.7, 2.0);
        close(s.current_a, 10.471975511965978);
        close(
            s.voltage_v,
            0.1 * 10.471975511965978 + 0.0954929658551372 * 12.0,
        );
        close(s.power_w, s.current_a * s.current_a * 0.1 + 1.0 * 12.0);
    }

    #[test]
    fn the_clip_keeps_the_voltage_within_the_supply_in_all_four_quadrants() {
        let m = u10();
        // No-load hip speed 24/(0.0955·6) = 41.888 rad/s.
        close(m.no_load_speed(), 24.0 / (m.kt * 6.0));
        for w in [-60.0, -41.0, -20.0, 0.0, 10.0, 30.0, 41.0, 45.0, 60.0] {
            for tau in [-40.0, -20.0, -1.0, 0.0, 1.0, 20.0, 40.0] {
                let Clip {
                    tau: u,
                    by_voltage: limited,
                    ..
                } = m.clip(tau, w);
                let v = m.step(u, w).voltage_v;
                let beyond = m.step(tau, w).voltage_v.abs() > 24.0 * (1.0 + 1e-12);
                assert!(v.abs() <= 24.0 * (1.0 + 1e-12), "{tau} at {w}: {v} V");
                if beyond && m.step(tau, w).current_a.abs() <= 36.0 {
                    assert!(limited, "{tau} at {w}: clipped by the voltage");
                }
                if !beyond && m.step(tau, w).current_a.abs() <= 36.0 {
                    assert_eq!(u, tau, "{tau} at {w}: within the limits, unchanged");
                }
            }
        }
        // At 30 rad/s the voltage would allow Kt·(24 − Kt·180)/0.1 = 6.5 N·m (68 A): the current
        // limit, Kt·36 = 3.44 N·m, binds.
        let Clip {
            tau: u,
            by_voltage: limited,
            ..
        } = m.clip(40.0, 30.0);
        close(u, 0.95 * 6.0 * m.kt * 36.0);
        assert!(!limited);
        // At 38 rad/s the voltage binds: Kt·(24 − Kt·228)/0.1 = 2.13 N·m (22.3 A).
        let Clip {
            tau: u,
            by_voltage: limited,
            ..
        } = m.clip(40.0, 38.0);
        let hi = m.kt * (24.0 - m.kt * 228.0) / 0.1;
        assert!((hi / m.kt - 22.3).abs() < 0.1, "{}", hi / m.kt);
        close(u, 0.95 * 6.0 * hi);
        assert!(limited);
        // Beyond the no-load speed the motor brakes whatever is asked.
        let c = m.clip(10.0, 45.0);
        assert!(c.tau < 0.0, "{c:?}");
        assert!(!c.overdriven);
        // Overdriven: Ke·g·ω beyond V + η²·R·I_max = 24 + 0.9025·3.6 = 27.249 V, i.e.
        // ω > 47.55 rad/s. Below it the clipped torque, held within the model's ctrlrange
        // η·τmax as MuJoCo applies it, asks at most the supply; above it, more.
        let edge = (24.0 + 0.95 * 0.95 * 0.1 * 36.0) / (m.kt * 6.0);
        assert!(!m.overdriven(edge * 0.999) && m.overdriven(edge * 1.001));
        let range = 0.95 * 6.0 * m.kt * 36.0;
        let applied = |w: f64| m.clip(0.0, w).tau.clamp(-range, range);
        let v = |w: f64| m.step(applied(w), w).voltage_v;
        assert!(v(edge * 0.999) <= 24.0, "{}", v(edge * 0.999));
        assert!(v(edge * 1.001) > 24.0, "{}", v(edge * 1.001));
        assert!(m.clip(10.0, 50.0).overdriven);
    }

    #[test]
    fn the_meter_adds_positive_power_and_copper_loss_over_the_push_off() {
        let m = [u10(); 2];
        let mut meter = Meter::new(&m, [2e-3, 0.0]);
        let a = [m[0].step(5.7, 2.0), m[1].step(-5.7, 2.0)];
        meter.record(&m, &a, [2.0, 2.0], 1e-3, true, false);
        meter.record(&m, &a, [2.0, 2.0], 1e-3, false, true);
        let e = meter.finish(Some(meter.push_off_energy()));
        let p0 = a[0].power_w.max(0.0) + a[1].power_w.max(0.0);
        close(e.electrical_energy_j, 1e-3 * p0);
        close(e.electrical_energy_total_j, 2e-3 * p0);
        close(e.electrical_energy_flight_j, 1e-3 * p0);
        let cu = 1e-3 * 0.1 * (a[0].current_a.powi(2) + a[1].current_a.powi(2));
        close(e.copper_loss_j, cu);
        close(e.current_rms_a[0], a[0].current_a.abs());
        assert_eq!(meter.finish(None).electrical_energy_j, 1e6);
        assert_eq!(Electrical::csv_columns().len(), e.csv_fields().len());
        // Takeoff at 10 rad/s: ½·2e-3·10² = 0.1 J in the left hip's rotor, none in the right's.
        // The peak speed, 2 rad/s, against the U10's no-load 24 V/(Kt·6) = 41.89 rad/s.
        meter.takeoff([10.0, 10.0]);
        let e = meter.finish(None);
        close(e.rotor_energy_takeoff_j[0], 0.1);
        assert_eq!(e.rotor_energy_takeoff_j[1], 0.0);
        close(
            e.motor_speed_share[0],
            2.0 / (24.0 / (60.0 / (2.0 * std::f64::consts::PI * 100.0) * 6.0)),
        );
    }
}
