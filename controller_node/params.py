"""Antilock controller parameters: ABLF law (27), the PBM baseline, and the controller's model copy."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from abs_hil.params import ScenarioError, param
from plant_node.params import AeroParams, AircraftParams, RunwayParams, TireParams, WheelParams


@dataclass(frozen=True)
class AblfParams:
    """Law (27) gains (Section 5.2: k = 100, k_a = 0.3, k_b = 0.05)."""
    k_per_s: float = param(100.0, gt=0, doc="k, convergence gain of the barrier law")
    k_a: float = param(0.3, gt=0, lt=1, doc="lower barrier: z > -k_a (k_a = k_c - lambda(0))")
    k_b: float = param(0.05, gt=0, lt=1, doc="upper barrier: z < k_b, so lambda < k_c = lambda* + k_b")
    reference_rate_per_s: float = param(1.0, gt=0, doc="fastest change of the slip reference when its target "
                                        "moves (a new surface, a new estimate); the law feeds its rate forward")


@dataclass(frozen=True)
class EstimatorParams:
    """`knowledge: estimated`: extremum seeking on the friction measured from deceleration
    (controller_node/estimator.py)."""
    filter_time_s: float = param(0.01, gt=0, le=1.0, doc="each of the two first-order filters on V and slip")
    memory_s: float = param(0.03, gt=0, le=10.0, doc="forgetting time of the slope's least-squares fit")
    gain_per_s: float = param(40.0, ge=0, doc="d(target)/dt per unit of (slope - target_slope), times lambda*^2/mu*")
    target_slope: float = param(0.1, ge=0, doc="d(mu)/d(lambda) sought: just on the stable side of the peak")
    dither_amplitude: float = param(0.01, ge=0, lt=0.1, doc="sine added to the slip target, amplitude")
    dither_hz: float = param(15.0, gt=0, doc="the dither's frequency")
    settle_band: float = param(0.02, gt=0, lt=1, doc="the slip is steady while within this of its recent mean")
    settle_s: float = param(0.04, ge=0, le=1.0, doc="the target moves only after the slip has been steady this "
                            "long (at touchdown, and after a new surface while the fit starts again)")
    change_share: float = param(0.15, gt=0, lt=1, doc="a measured mu this share off the fitted line is a new "
                                "surface: the fit starts again (and on a drop, the target from below)")
    max_rate_per_s: float = param(0.5, gt=0, doc="the target moves at most this fast")
    slip_spread_floor: float = param(0.0005, gt=0, doc="regularises the fit when the slip hardly moves")
    min_slip: float = param(0.01, gt=0, lt=1, doc="the target stays at or above this")
    max_slip: float = param(0.25, gt=0, lt=1, doc="the target stays at or below this (and below k_a)")
    min_speed_mps: float = param(5.0, ge=0, doc="the target is held below this aircraft speed")


@dataclass(frozen=True)
class PbmParams:
    """Pressure-bias-modulated antiskid (structure in controller_node/pbm.py, tuning in docs/pbm.md);
    its valve releases from the pilot's metered command, `controller.pedal_torque_nm`.

    The defaults land the paper scenario on Table 3's PBM row (24.4 s / 885 m): with the BLDC
    actuator 23.47 s / 904.4 m, 1.40 x ABLF's distance (docs/pbm.md). They are the mid-speed
    tuning (slip 0.21 over 25-50 m/s, 21.0 s / 779 m) with v_set 5 m/s instead of 7.5 m/s.
    """
    reference: str = param("measured", choices=("measured", "estimated"),
                           doc="reference velocity V_ref: the measured aircraft speed, or estimated "
                               "from wheel speed (follows it up at once, falls at most at the limit)")
    reference_decel_limit_mps2: float = param(6.0, gt=0, le=50.0,
                                              doc="estimated reference: fastest fall of V_ref")
    slip_speed_setpoint_mps: float = param(5.0, gt=0, le=50.0,
                                           doc="v_set: allowed slip velocity V_ref - R_g*w (constant; 7.5 is "
                                               "the mid-speed tuning)")
    bias_rise_nm_per_mps_s: float = param(8000.0, ge=0,
                                          doc="bias integrator gain while e > 0 (skid): dB/dt = K*e")
    bias_bleed_nm_per_s: float = param(750.0, ge=0, doc="bias bleed-off rate while e <= 0: dB/dt = -rate")
    proportional_gain_nm_per_mps: float = param(25.0, ge=0, doc="proportional release K_p*e (both signs)")
    transient_gain_nm_per_mps: float = param(1000.0, ge=0,
                                             doc="transient release per m/s of e above the threshold")
    transient_threshold_mps: float = param(4.0, ge=0, doc="error e above which the transient term acts")
    lead_zero_s: float = param(0.015, ge=0, le=1.0, doc="lead filter zero time constant tau_z")
    lead_pole_s: float = param(0.005, gt=0, le=1.0, doc="lead filter pole time constant tau_p")


@dataclass(frozen=True)
class FailsafeParams:
    """Antiskid supervision (controller_node/supervisor.py)."""
    failsafe_torque_nm: float = param(2500.0, ge=0, doc="FAILSAFE: capped direct-braking torque "
                                      "(alternate brake with its pressure cap)")
    speed_timeout_cycles: float = param(10.0, gt=0, doc="FAILSAFE when no valid speed frame came for this many "
                                        "frame periods (a lost frame or two is bridged by the last one)")
    recover_samples: int = param(20, ge=1, doc="good consecutive speed samples before leaving FAILSAFE")
    wheel_overspeed_mps: float = param(2.0, gt=0, doc="implausible: R_g*w above V_x by more than this")
    max_speed_step_mps: float = param(1.0, gt=0, doc="implausible: V_x change between two samples above this")
    locked_wheel_slip: float = param(0.7, gt=0, le=1, doc="locked-wheel protection: release above this slip")
    locked_wheel_min_speed_mps: float = param(12.0, ge=0, doc="locked-wheel protection active above this V_x "
                                              "(about 25 kt, as on transport aircraft)")


KT_MPS = 1852.0 / 3600.0


# 737NG maintenance and operating manuals as publicly mirrored (manual figures, not regulation;
# /work/shared/notes/brake-control-practice.md): hydroplane protection releases a wheel 50 kt below the
# inertial ground speed; touchdown protection holds the brakes released in the air, and until 0.7 s
# after the wheels spin up to 70 kt or 3 s of ground mode, whichever first.
HYDROPLANE_50_KT_MPS = 50 * KT_MPS
SPIN_UP_70_KT_MPS = 70 * KT_MPS


@dataclass(frozen=True)
class ProtectionsParams:
    """Hydroplane and touchdown protection (controller_node/supervisor.py, docs/safety.md), each in the
    supervisor's per-wheel decision: one wheel's rim speed R_g*w against the reference speed V_x."""
    hydroplane_enabled: bool = param(True, doc="hydroplane protection: the brake released (torque 0, STATUS "
                                     "HYDROPLANE_RELEASE) while R_g*w is more than hydroplane_speed_delta_mps "
                                     "below V_x (737NG)")
    hydroplane_speed_delta_mps: float = param(HYDROPLANE_50_KT_MPS, gt=0, le=100.0,
                                              doc="hydroplane protection: the wheel this far below V_x is "
                                                  "released (50 kt, 737NG)")
    touchdown_enabled: bool = param(True, doc="touchdown protection: brake torque 0 (STATUS "
                                    "TOUCHDOWN_PROTECTION) while not weight on wheels, and after touchdown until "
                                    "R_g*w has been above touchdown_spin_up_speed_mps for touchdown_spin_up_s, or "
                                    "touchdown_ground_s of continuous weight on wheels, whichever first (737NG); "
                                    "it arms when the controller sees the aircraft in the air")
    touchdown_spin_up_speed_mps: float = param(SPIN_UP_70_KT_MPS, gt=0, le=100.0,
                                               doc="touchdown protection: the spin-up speed (70 kt, 737NG)")
    touchdown_spin_up_s: float = param(0.7, ge=0, le=10.0, doc="touchdown protection: released until this long "
                                       "after the wheel's spin-up (0.7 s, 737NG)")
    touchdown_ground_s: float = param(3.0, ge=0, le=30.0, doc="touchdown protection: released at most this long "
                                      "of continuous weight on wheels (3 s of ground mode, 737NG)")


@dataclass(frozen=True)
class PairLockedWheelParams:
    """Locked-wheel protection between the wheels of a pair (controller_node/channels.py), where there
    are channels per wheel or per pair: a wheel turning slower than `speed_ratio` of its pair partner
    is released, above `min_speed_mps` (737NG: 30 % of its pair's, inactive below 25 kt; maintenance
    and operating manuals as publicly mirrored, not regulation)."""
    enabled: bool = param(True, doc="release a wheel far slower than its pair partner")
    speed_ratio: float = param(0.3, gt=0, lt=1, doc="released below this fraction of its partner's speed (737NG: 30 %)")
    min_speed_mps: float = param(25 * KT_MPS, ge=0, doc="inactive below this V_x (737NG: 25 kt)")


# The A320's fallback without its inertial reference: the highest wheel speed, falling at most at 1.7 m/s^2
# (maintenance documentation as publicly mirrored, a secondary source; ../shared/notes/brake-control-practice.md).
A320_WHEEL_REFERENCE_DECEL_MPS2 = 1.7
WHEELS_REFERENCE_CAPS = ("brakes", "fixed")


@dataclass(frozen=True)
class WheelsReferenceParams:
    """controller.reference_speed wheels (controller_node/reference_speed.py, docs/reference-speed.md):
    the reference follows the fastest wheel up and falls at most at a cap; a scheduled release of one
    channel at a time lets its wheel spin up to free rolling and re-anchors the reference on it."""
    cap: str = param("brakes", choices=WHEELS_REFERENCE_CAPS, doc="the reference's fastest fall: brakes (the "
                     "deceleration the brakes command: eq. (4) with each tyre's force (T_b + I dw/dt + B w)/R_g "
                     "from its commanded torque, and the model copy's aero forces, plus cap_margin_mps2) or fixed "
                     "(fixed_cap_mps2)")
    cap_margin_mps2: float = param(0.1, ge=0, le=20.0, doc="cap brakes: added to the brakes' deceleration "
                                   "(the actuator's lag, the spin-up of a released wheel)")
    fixed_cap_mps2: float = param(A320_WHEEL_REFERENCE_DECEL_MPS2, gt=0, le=50.0, doc="cap fixed: the fastest "
                                  "fall (1.7 m/s^2, the A320's without its inertial reference)")
    release_gap_s: float = param(2.0, ge=0, le=60.0, doc="a scheduled release starts this long after the "
                                 "previous one ended (the first this long after the start), on the next channel in "
                                 "turn (0: none, the cap alone; the single channel has none, its laws release "
                                 "by themselves)")
    release_min_s: float = param(0.03, gt=0, le=5.0, doc="a scheduled release (torque 0, STATUS REFERENCE_RELEASE) "
                                 "lasts at least this long (the brake's release)")
    release_max_s: float = param(0.6, gt=0, le=10.0, doc="a scheduled release whose wheel has not spun up after "
                                 "this long ends without re-anchoring the reference")
    spun_up_accel_mps2: float = param(0.5, ge=-20.0, le=50.0, doc="the released wheel is spun up (free rolling: "
                                      "the reference re-anchors on its R_g*w, up or down) once its rim acceleration "
                                      "over accel_window_s is at most this: it has stopped gaining on the aircraft")
    accel_window_s: float = param(0.01, gt=0, le=1.0, doc="the window of the wheels' rim accelerations (the "
                                  "spin-up, and I dw/dt in the brakes' cap)")

    def check(self, path: str) -> None:
        if self.release_min_s >= self.release_max_s:
            raise ScenarioError(f"{path}.release_min_s: {self.release_min_s} must be shorter than "
                                f"{path}.release_max_s = {self.release_max_s}")


@dataclass(frozen=True)
class RtoArmingParams:
    """The RTO mode's arming and engagement (737 and 777 FCOM as publicly mirrored, operating-manual
    figures): it arms on the ground below 60 kt, and brakes at full antiskid only when the take-off
    is rejected above about 90 kt with the thrust at idle. This bus does not carry the thrust levers:
    the controller takes the thrust as idle when the measured acceleration falls below idle_accel_mps2."""
    arm_below_mps: float = param(60 * KT_MPS, gt=0, doc="RTO arms only when the first speed sample is below "
                                 "this (60 kt); above it, it stays OFF and the pedal command applies")
    engage_above_mps: float = param(90 * KT_MPS, ge=0, doc="RTO braking engages only above this speed (90 kt); "
                                    "a reject below it leaves the brakes to the pedal (disarm_at_s)")
    idle_accel_mps2: float = param(1.0, doc="thrust idle: the measured acceleration -dV/dt below this (take-off "
                                   "thrust gives the 15 t aircraft about 4 m/s^2, idle about -0.1)")


@dataclass(frozen=True)
class AutobrakeParams:
    """`controller.brake_command: autobrake` (controller_node/autobrake.py, docs/brake-commands.md)."""
    mode: str = param("lo", choices=("lo", "med", "max", "rto"),
                      doc="lo: 1.7 m/s^2, med: 3.0 m/s^2 (A320 FCOM), max: full antiskid braking, rto: full "
                          "antiskid braking once a take-off is rejected (controller.autobrake.rto)")
    onset_delay_s: float | None = param(None, ge=0, le=60.0, doc="from touchdown (t = 0) to the first brake "
                                        "command; unset: the A320's, lo 4 s, med 2 s, max 0 s")
    decel_ramp_mps3: float = param(1.5, gt=0, le=100.0, doc="after the onset the target deceleration rises at "
                                   "this rate to the mode's (chosen: lo's 1.7 m/s^2 in 1.1 s)")
    decel_filter_s: float = param(0.05, gt=0, le=2.0, doc="time constant of each of the two first-order lags on "
                                  "the differentiated reference ground speed (the measured deceleration)")
    proportional_gain: float = param(0.5, ge=0, le=20.0, doc="deceleration demand per m/s^2 of error (k_p)")
    integral_gain_per_s: float = param(2.0, ge=0, le=100.0, doc="deceleration demand per m/s^2 of error and "
                                       "second (k_i)")
    disarm_at_s: float | None = param(None, ge=0, doc="the pilot presses the pedal at this time: the autobrake "
                                      "disarms and the pedal command applies (ramped); unset: never")
    rto: RtoArmingParams = param(default_factory=RtoArmingParams)


# 10 kt: between the 737NG's skid-control dropout below 8 kt and the A320's antiskid dropout below
# 20 kt ground speed (737NG and A320 FCOM/AMM as publicly mirrored: manual figures, not regulation).
DROPOUT_10_KT_MPS = 10 * 1852.0 / 3600.0


@dataclass(frozen=True)
class SensorCheckParams:
    """Wheel-speed transducer monitoring (controller_node/supervisor.py): a sensor found stuck, noisy
    or lastingly implausible is declared failed, for the rest of the landing; that wheel's antiskid
    is then inoperative (STATUS SENSOR_FAILED) and its brake degraded (MODE FAILSAFE)."""
    min_speed_mps: float = param(DROPOUT_10_KT_MPS, ge=0, doc="the checks run above this V_x only (10 kt): "
                                 "lower, the antiskid is off or nearly, and a wheel at walking pace is stiff")
    stuck_samples: int = param(200, ge=2, doc="stuck: this many successive wheel-speed samples bit for bit "
                               "equal while V_x is above min_speed_mps")
    noise_window_s: float = param(0.1, gt=0, le=10.0, doc="noisy: time constant of the running mean square of "
                                  "the wheel speed's second differences")
    noise_sd_limit_radps: float = param(0.6, gt=0, doc="noisy: failed when that mean square, as the sd of white "
                                        "noise it would mean (second differences of white noise: 6 sd^2), "
                                        "exceeds this")
    implausible_samples: int = param(200, ge=1, doc="implausible: this many successive samples of the wheel "
                                     "faster than the aircraft (failsafe.wheel_overspeed_mps) declare it failed")
    failed_torque_nm: float = param(6667.0, ge=0, doc="degraded brake of a failed sensor's wheel: the pilot's "
                                    "command capped at this (A320: 1000 psi with antiskid off, a third of its "
                                    "3000 psi system; a third of the paper's T_max)")


@dataclass(frozen=True)
class SensorParams:
    """What the controller measures and when its command acts (controller_node/sensors.py)."""
    wheel_speed_noise_sd_radps: float = param(0.0, ge=0, doc="noise on every wheel-speed sample, standard "
                                              "deviation (approximately Gaussian, bounded at 3.46 sd)")
    noise_seed: int = param(0, ge=0, doc="the noise's stream: the same seed, the same noise")
    latency_periods: int = param(0, ge=0, le=100, doc="the torque reference acts this many control periods "
                                 "after the sample it answers (none before the first one)")


@dataclass(frozen=True)
class ControllerModel:
    """The controller's own copy of the plant model (defaults: the scenario's plant values)."""
    aircraft: AircraftParams = param(default_factory=AircraftParams)
    aero: AeroParams = param(default_factory=AeroParams)
    wheel: WheelParams = param(default_factory=WheelParams)
    tire: TireParams = param(default_factory=TireParams)
    runway: RunwayParams = param(default_factory=RunwayParams)


BUILT_IN_LAWS = ("ablf", "pbm", "off")
# single: one channel on the slowest wheel, every brake alike (the paper's assumption (v), and all the
# bus carries yet); individual: a channel per braked wheel (the 737's normal brake system); paired: a
# channel per pair of wheels, each pair commanded from its slower wheel (the 737's alternate system).
CHANNEL_MODES = ("single", "individual", "paired")
REFERENCE_SPEEDS = ("measured", "inertial", "wheels")
BRAKE_COMMANDS = ("pedal", "autobrake")
# With the paper's k = 100, law (27) corrects a slip above its reference at k*k_b^2 = 0.25 /s: with
# an estimated friction model the slip settles above the reference and the landing creeps on at
# low speed (docs/knowledge.md). 5 /s is k = 2000 at k_b = 0.05.
MIN_ESTIMATED_RATE_PER_S = 5.0


@dataclass(frozen=True)
class ControllerParams:
    type: str = param("ablf", doc="antilock law: ablf, pbm, off, or a law of your own, package.module:ClassName "
                                  "or path/to/file.py:ClassName (controller_node/law.py)")
    params: dict[str, Any] = param(default_factory=dict, doc="the parameters handed to a law of your own")
    knowledge: str = param("known", choices=("known", "fixed", "estimated"),
                           doc="what ABLF knows of the runway: 'known' follows the surface under the wheel "
                               "(its model copy of tire and runway.segments, by the distance it integrates from "
                               "the measured speed); 'fixed' keeps controller.model.tire all the way; "
                               "'estimated' starts from controller.model.tire and estimates lambda* and mu "
                               "online (controller.estimator)")
    period_s: float = param(1e-3, gt=0, doc="control period (zero-order hold between samples)")
    torque_max_nm: float = param(20000.0, gt=0, doc="saturation T_max of the torque reference")
    ablf: AblfParams = param(default_factory=AblfParams)
    estimator: EstimatorParams = param(default_factory=EstimatorParams)
    pbm: PbmParams = param(default_factory=PbmParams)
    model: ControllerModel = param(default_factory=ControllerModel,
                                   doc="overrides of the plant model seen by the controller")
    failsafe: FailsafeParams = param(default_factory=FailsafeParams)
    protections: ProtectionsParams = param(default_factory=ProtectionsParams)
    sensors: SensorParams = param(default_factory=SensorParams)
    sensor_check: SensorCheckParams = param(default_factory=SensorCheckParams)
    dropout_speed_mps: float = param(DROPOUT_10_KT_MPS, ge=0, doc="antiskid off below this V_x, the wheel then "
                                     "gets the pilot's command (10 kt, between the 737NG's 8 kt and the A320's "
                                     "20 kt; the paper: 0.1 m/s)")
    pedal_torque_nm: float = param(20000.0, ge=0, doc="the pilot's full metered brake command: what PBM's valve "
                                   "releases from, and what the wheel gets below the dropout")
    pedal_ramp_nm_per_s: float = param(10000.0, gt=0, doc="when the antiskid hands over (the dropout, a failed "
                                       "sensor) or the autobrake disarms, the torque moves from the last command "
                                       "to the new one at this rate (a drop is not delayed)")
    brake_command: str = param("pedal", choices=BRAKE_COMMANDS, doc="the pilot's command the antiskid limits: "
                               "pedal (pedal_torque_nm) or autobrake (controller.autobrake)")
    autobrake: AutobrakeParams = param(default_factory=AutobrakeParams)
    channels: str = param("single", choices=CHANNEL_MODES, doc="antiskid channels: single (one on the slowest "
                          "wheel, every brake alike: the paper's, on classical CAN frames), individual (one per "
                          "braked wheel) or paired (one per pair, from its slower wheel); over the bus these two "
                          "send a CAN FD frame per wheel (docs/bus.md)")
    pairs: tuple[tuple[int, ...], ...] = param((), doc="the pairs, by wheel number (1 = left outboard), for paired "
                                               "mode and the pairs' locked-wheel protection; none: the k-th left "
                                               "wheel with the k-th right wheel, the 737's 1-3 and 2-4")
    pair_locked_wheel: PairLockedWheelParams = param(default_factory=PairLockedWheelParams)
    reference_speed: str = param("measured", choices=REFERENCE_SPEEDS, doc="what slip is computed against: measured "
                                 "(the aircraft's true ground speed, the paper's), inertial (the inertial "
                                 "reference's ground speed and acceleration, inertial.*, fused; over the bus in "
                                 "PLANT_Inertial) or wheels (no aircraft speed from outside: the fastest wheel, a "
                                 "capped fall and scheduled releases, controller.wheels_reference; in process only, "
                                 "yet)")
    inertial_fusion_gain_per_s: float = param(2.0, gt=0, le=100.0, doc="inertial: the complementary filter's "
                                              "pull towards the measured ground speed (its noise is filtered "
                                              "above this, the acceleration's bias costs bias / this)")
    inertial_timeout_s: float = param(0.1, gt=0, le=5.0, doc="inertial: with no new inertial sample for longer "
                                      "than this the inertial reference is declared failed, for the rest of the "
                                      "landing: channels per wheel revert to the wheels' reference "
                                      "(controller.wheels_reference; NODE_STATE DEGRADED), the single channel's "
                                      "antiskid goes inoperative (STATUS REFERENCE_FAILED); longer than "
                                      "the inertial reference's sample period (0.1 s: five of PLANT_Inertial's 20 ms)")
    wheels_reference: WheelsReferenceParams = param(default_factory=WheelsReferenceParams)

    def check(self, path: str) -> None:
        if self.brake_command == "autobrake" and self.type == "off":
            raise ScenarioError(f"{path}.brake_command: autobrake needs an antiskid law to limit it (antiskid has "
                                f"priority, 14 CFR 25.735), and {path}.type off has none")
        if self.brake_command == "pedal" and self.autobrake != AutobrakeParams():
            raise ScenarioError(f"{path}.autobrake: set, but {path}.brake_command is pedal: set "
                                f"{path}.brake_command=autobrake too")
        if self.reference_speed == "wheels":
            self._check_wheels(path)
        if self.type not in BUILT_IN_LAWS:
            from .law import make_external_law  # imports the law, and builds it once: its own checks
            make_external_law(self, 0.1, self.period_s)
        if self.knowledge == "estimated":
            self._check_estimated(path)
        tires = [self.model.tire] + ([seg.tire for seg in self.model.runway.segments]
                                     if self.knowledge == "known" else [])
        for tire in tires:      # every lambda* the law will target
            lam = tire.optimal_slip
            if self.ablf.k_a <= lam:
                raise ScenarioError(f"{path}.ablf.k_a: {self.ablf.k_a} must exceed lambda* = {lam}, "
                                    "or the initial slip 0 lies outside the barrier")
            if lam + self.ablf.k_b >= 1.0:
                raise ScenarioError(f"{path}.ablf.k_b: lambda* + k_b = {lam + self.ablf.k_b} must stay below 1")

    def _check_wheels(self, path: str) -> None:
        if self.channels == "single" and self.type == "ablf":
            raise ScenarioError(f"{path}.channels: single with {path}.reference_speed wheels: ABLF holds its one "
                                "channel at lambda* and never releases, so no wheel spins up to re-anchor the "
                                "reference (releasing every brake at once left the paper landing unstopped at 120 s): "
                                "use individual or paired (docs/reference-speed.md)")
        if self.type == "pbm" and self.pbm.reference == "estimated":
            raise ScenarioError(f"{path}.pbm.reference: estimated is PBM's own wheel reference; with "
                                f"{path}.reference_speed wheels PBM takes the wheels' reference: set it to measured")

    def _check_estimated(self, path: str) -> None:
        a, rate = self.ablf, self.ablf.k_per_s * self.ablf.k_b ** 2
        if rate < MIN_ESTIMATED_RATE_PER_S:
            raise ScenarioError(
                f"{path}.ablf.k_per_s: {a.k_per_s} is too weak for knowledge 'estimated': law (27) pulls "
                f"a slip above its reference back at k*k_b^2 = {rate:g} /s, and "
                f"an estimate needs at least {MIN_ESTIMATED_RATE_PER_S:g} /s (k_per_s >= "
                f"{MIN_ESTIMATED_RATE_PER_S / a.k_b ** 2:g} with k_b = {a.k_b:g}; docs/knowledge.md)")
        if self.estimator.max_slip >= a.k_a:
            raise ScenarioError(f"{path}.estimator.max_slip: {self.estimator.max_slip} must stay below "
                                f"ablf.k_a = {a.k_a}, or slip 0 can leave the barrier")
