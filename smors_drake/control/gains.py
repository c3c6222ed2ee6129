"""Gains and modes of the paper's controller (typed; loaded from the scenario file)."""

import dataclasses

from smors_drake.yaml_io import spec

ALLOCATIONS = ("pseudoinverse", "bounded")
ARM_CONTROLS = ("pfl", "impedance")


@dataclasses.dataclass
class ControllerGains:
    """Diagonal gains of the paper's controller (per axis where a list)."""

    # Ranges: the hover of diagrams/hover.yaml linearised and sampled at 2 ms stays stable with each gain
    # alone at either end (tests/option_matrix.py --linearize: k_p 3e3, k_p_arm 1e5, k_v and k_d_arm 1e3,
    # k_w 1e3 and 0.01 were not).
    k_p: list[float] = spec(factory=lambda: [16.0, 16.0, 16.0], length=3, lo=0.01, hi=1e3)  # 1/s^2
    k_v: list[float] = spec(factory=lambda: [8.0, 8.0, 8.0], length=3, lo=0.01, hi=400.0)  # 1/s
    k_R: list[float] = spec(factory=lambda: [100.0, 100.0, 100.0], length=3, lo=0.01, hi=1e4)  # 1/s^2
    k_w: list[float] = spec(factory=lambda: [20.0, 20.0, 20.0], length=3, lo=0.1, hi=400.0)  # 1/s
    k_p_arm: float = spec(400.0, lo=0.01, hi=3e4)  # 1/s^2
    k_d_arm: float = spec(40.0, lo=0.01, hi=400.0)  # 1/s
    # "pfl": the arm tip depths are tasks of the feedback linearisation (9 tasks).
    # "impedance": each tendon is a spring-damper on its tip depth about the hover torque,
    #   tau_i = tau_hover + k_imp (w_d - w) + d_imp (w_d' - w'), and the six thrusts alone
    #   linearise the body with the arm accelerations left free (12 x 12 solve). In ground
    #   contact the tip cannot follow a task; a PFL arm then inverts a tip pinned to the
    #   ground and chatters between the tendon limits, an impedance arm just yields.
    arm_control: str = spec("pfl", choices=ARM_CONTROLS)
    k_imp_arm_Nm_per_m: float = spec(20.0, lo=0.0, hi=1e3)  # N m per m of tip depth error
    d_imp_arm_Nms_per_m: float = spec(2.0, lo=0.0, hi=1e2)  # N m s per m
    # Task weights of the bounded allocation: [position, attitude, arm]. Attitude and arm tips
    # before position: a saturated multirotor that keeps its attitude keeps its thrust where
    # it is needed, and with a light arm weight (0.01 or 10 were tried) the QP spent the
    # tendons as reaction wheels for the hub, the arms swung and the vehicle flipped.
    bounded_task_weights: list[float] = spec(factory=lambda: [1.0, 100.0, 100.0], length=3, lo=1e-6, hi=1e6)


@dataclasses.dataclass
class ContactLaw:
    """What the controller does while the legs are on the ground (``controller.contact_law``).

    With ``enabled`` a tip-contact sensor (``systems.contact_sensor``) gives a contact phase
    s in [0, 1] and the task accelerations blend from the flight law to the contact law,
    nu = (1 - s) nu_flight + s nu_contact, with

        nu_p,contact = S_p (k_p e_p + k_v e_v) + S_a a_d + (w - 1) g e_z
        nu_R,contact = s_R (k_R e_R + k_w e_w) + wdot_d

    (S_p, S_a diagonal scales, w the share of the weight the rotors hold). The defaults let
    the legs carry the landing: the rotors hold the vehicle's weight, the vertical feedback
    and the ball's vertical acceleration are off, horizontal and attitude feedback stay on.
    Disabled (the default), the law is the paper's throughout.
    """

    enabled: bool = False
    hold_weight_fraction: float = spec(1.0, lo=0.0, hi=2.0)  # w: 1 = the rotors hold the whole weight in contact
    position_feedback_scale: list[float] = spec(factory=lambda: [1.0, 1.0, 0.0], length=3, lo=0.0, hi=2.0)  # S_p
    acceleration_scale: list[float] = spec(factory=lambda: [1.0, 1.0, 0.0], length=3, lo=0.0, hi=2.0)  # S_a (x y z)
    attitude_feedback_scale: float = spec(1.0, lo=0.0, hi=2.0)  # s_R
