"""The two nominal motions of the paper as hybrid models (Section II-C, Figs. 2-3) with their
columns of Tables 9-12. Knot counts and duration bounds are ours (the paper gives the
resulting durations: 4 s with 1 s sitting; about 6 s)."""

from __future__ import annotations

from .transcription import DomainSpec, MotionSpec


def chair_to_stand(knots: tuple[int, int] = (11, 26)) -> MotionSpec:
    """Sitting, then standing (joints extend while the CoM moves forward)."""
    return MotionSpec(
        name="chair_to_stand",
        domains=(
            DomainSpec("sitting", True, knots[0], (1.0, 1.5), "sp_both_opt", "chair_fz_zero", knee_rate_bounded=False),
            DomainSpec("standing", False, knots[1], (2.0, 3.5), "sp_both_opt", "end"),
        ),
        chair_rate_kg_s=117.9,
        final_com_polygon="sp_feet_opt",
    )


def chair_to_crouch_to_stand(knots: tuple[int, int, int] = (11, 16, 36), k5: float = 10.0) -> MotionSpec:
    """Sitting, standing shift (the CoM moves over the feet; eq. 16 keeps the knees bent),
    standing extend (the joints extend with the ZMP in SP_feet_opt and no user force)."""
    return MotionSpec(
        name="chair_to_crouch_to_stand",
        domains=(
            DomainSpec("sitting", True, knots[0], (1.3, 2.0), "sp_both_opt", "chair_fz_zero", knee_rate_bounded=False),
            DomainSpec(
                "standing_shift",
                False,
                knots[1],
                (1.0, 3.0),
                "sp_both_opt",
                "zmp_in_feet_polygon",
                user_force_zero_at_end=True,
                knee_terminal_weight=k5,
            ),
            DomainSpec("standing_extend", False, knots[2], (1.5, 3.5), "sp_feet_opt", "end", user_force=False),
        ),
        chair_rate_kg_s=90.7,
        final_com_polygon="sp_feet_ss",
    )


MOTIONS = {"chair-to-stand": chair_to_stand, "chair-to-crouch-to-stand": chair_to_crouch_to_stand}
