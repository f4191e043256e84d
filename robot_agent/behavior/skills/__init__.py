"""Skills: the leaves of a behaviour tree (issue 4). Each skill is a
`Behavior[Situation, DriveCommand]` of `robot_agent.behavior.framework` with its own invocation
(domain) and commitment, tuning in a frozen dataclass, and an output in the robot frame.

===============  ===========================================  ==========================================
skill            invocation                                   commitment
===============  ===========================================  ==========================================
GoTo             pose known, not at the target                not within `finish` of the tolerances
Face             pose known, heading error > tolerance        heading error > finish * tolerance
ApproachBall     pose and ball known, ball not in the mouth   same
InterceptBall    ... and the ball rolls >= min_ball_speed     ... rolls >= keep_ball_speed
Dribble          ball in the mouth, target farther than tol   ... farther than finish * tol
TurnWithBall     ball in the mouth, heading error > tol       heading error > finish * tol
Pass             ball in the mouth, a flat or chip pass       same
ChipKick         ball in the mouth, obstacle on the flat      same
                 line, a chip clears it
Shoot            ball in the mouth, near the goal, an aim     same
                 beating the keeper
Block            pose and ball known                          same
Mark             pose known, an opponent to mark              same
===============  ===========================================  ==========================================

Modules: `situation` (the input type), `motion`, `ball`, `kicks`, `defence`.
"""

from robot_agent.behavior.skills.ball import (
    ApproachBall,
    ApproachParams,
    Dribble,
    DribbleParams,
    InterceptBall,
    InterceptParams,
    TurnWithBall,
    TurnWithBallParams,
    dribble_command,
    meet_point,
    turn_with_ball_command,
)
from robot_agent.behavior.skills.defence import Block, BlockParams, Mark, MarkParams, block_point, mark_point, opponent_to_mark
from robot_agent.behavior.skills.kicks import (
    ChipKick,
    ChipParams,
    ChipShot,
    ChipShotParams,
    KickPlan,
    Pass,
    PassParams,
    Shoot,
    ShootParams,
    beats_keeper,
    chip_height,
    chip_speed_for_range,
    choose_goal_aim,
    line_blockers,
    pass_speed,
    plan_chip,
    plan_chip_shot,
    plan_pass,
)
from robot_agent.behavior.skills.motion import Face, FaceParams, GoTo, GoToParams, MotionParams, avoid_direction, drive
from robot_agent.behavior.skills.situation import OPPONENT_GOAL, OWN_GOAL, Situation

__all__ = [
    "OPPONENT_GOAL",
    "OWN_GOAL",
    "ApproachBall",
    "ApproachParams",
    "Block",
    "BlockParams",
    "ChipKick",
    "ChipParams",
    "ChipShot",
    "ChipShotParams",
    "Dribble",
    "DribbleParams",
    "Face",
    "FaceParams",
    "GoTo",
    "GoToParams",
    "InterceptBall",
    "InterceptParams",
    "KickPlan",
    "Mark",
    "MarkParams",
    "MotionParams",
    "Pass",
    "PassParams",
    "Shoot",
    "ShootParams",
    "Situation",
    "TurnWithBall",
    "TurnWithBallParams",
    "avoid_direction",
    "beats_keeper",
    "block_point",
    "chip_height",
    "chip_speed_for_range",
    "choose_goal_aim",
    "dribble_command",
    "drive",
    "line_blockers",
    "mark_point",
    "meet_point",
    "opponent_to_mark",
    "pass_speed",
    "plan_chip",
    "plan_chip_shot",
    "plan_pass",
    "turn_with_ball_command",
]
