"""The soccer strategy of the Brainstormers Tribots on the behaviour framework (paper 5; issue 4):
a tree of small behaviours, each owning its invocation and commitment, combined by the generic
arbitrators of 5.1.4. Registered as the behaviour component "tribots"
(`robot_agent.components`); `TribotsStrategy` runs the tree once a cycle.

Modules, one concept each:

- `params`: every tuning number (`StrategyParams`) and the team's live strategy parameters
  (`TeamStrategy`: pass readiness, aggressiveness, defensive line, ...);
- `situation`: `PlaySituation`, the skills' situation with the game's facts cached per cycle;
- `team`: the captain's messages (pass announcements, "set play taken") and `TeamMemory` (5.2);
- `common`: guarded arbitrators (a role or a phase as a subtree's precondition), positioning,
  legal targets, kicks;
- `formation`: where each role stands;
- `attack`: going for the ball and kicking on contact;
- `ball_play`: the captain with the ball (shot, pass, escape, dribble, clearance);
- `perception`: the behaviours of 5.3 (stereo goalkeeper, scanning, spreading out, the watcher);
- `roles`: normal play, the role subtrees;
- `set_plays`: own and opponent set plays, drop ball, stops;
- `root`: the root and `TribotsStrategy`; `trace`: an optional decision trace for tuning.

The tree (``TribotsStrategy().behavior_tree().render()``); "when ..." is the guard of a subtree
(its invocation and commitment are the generic ones of eqs. (5), (6) and the guard):

    TribotsStrategy (highest priority first)
     |-- Stopped (highest priority first, when the referee stopped the game)
     |   |-- Park
     |   `-- StandStill
     |-- GameOver (highest priority first, when the game ended)
     |   `-- StandStillAfterGame
     |-- OwnSetPlay (highest priority first, when an own set play)
     |   |-- LostAtOwnKickoff
     |   |-- OwnPenalty (highest priority first, when the own penalty is taken by this robot)
     |   |   `-- PenaltyKick (finish plan)
     |   |       |-- ShootLeftCorner
     |   |       `-- ShootRightCorner
     |   |-- PrepareSetPiece
     |   |-- TakeOwnSetPiece (highest priority first, when this robot takes the own set piece)
     |   |   |-- WaitAfterSetPiece
     |   |   |-- ReleaseBall
     |   |   `-- TakeSetPiece (finish plan)
     |   |       |-- WaitForFreeMate
     |   |       |-- PlaySetPiece
     |   |       `-- GetSetPieceBall
     |   |-- KeeperAtOwnSetPlay (highest priority first, when role goalkeeper)
     |   |   `-- KeepGoalAtOwnSetPlay
     |   `-- OthersAtOwnSetPlay (highest priority first, when not the taker)
     |       |-- ReceivePass (highest priority first, when a pass announced to it)
     |       |   |-- TakePass
     |       |   |-- InterceptPass
     |       |   `-- WaitForPass
     |       |-- KickoffPosition
     |       |-- PenaltyPosition
     |       |-- OfferSetPiecePass
     |       `-- SupportSetPlay
     |-- OpponentSetPlay (highest priority first, when an opponent set play)
     |   |-- LeaveKeepOff
     |   |-- LostAtOpponentKickoff
     |   |-- KeeperAtOpponentSetPlay (highest priority first, when role goalkeeper)
     |   |   `-- KeepGoalAtOpponentSetPlay
     |   |-- WatchSetPlay
     |   |-- KickoffDefence
     |   |-- MarkSetPlayReceiver
     |   `-- KeepDistance
     |-- DropBall (highest priority first, when a drop ball is prepared)
     |   |-- LeaveDropBall
     |   |-- KeeperAtDropBall (highest priority first, when role goalkeeper)
     |   |   `-- KeepGoalAtDropBall
     |   |-- DropBallContest
     |   `-- DropBallPosition
     |-- NormalPlay (highest priority first, when the game runs)
     |   |-- Goalkeeper (highest priority first, when role goalkeeper)
     |   |   |-- KeeperClearBall
     |   |   |-- KeeperKicksAway
     |   |   |-- SaveShot
     |   |   |-- KeeperGetsBall
     |   |   |-- FaceBallForStereo
     |   |   |-- KeepGoal
     |   |   `-- ScanForBall
     |   |-- Captain (highest priority first, when ball in the mouth)
     |   |   |-- ClearBall
     |   |   |-- ChipOverKeeper
     |   |   |-- ShootNow
     |   |   |-- TurnToChip
     |   |   |-- ShootAtOpenCorner
     |   |   |-- DribbleOnFreeWay
     |   |   |-- ShootAtGoal
     |   |   |-- PlayPass (sequence)
     |   |   |   |-- AnnouncePass
     |   |   |   `-- KickPass
     |   |   |-- EscapePressure
     |   |   |-- DribbleTowardsGoal
     |   |   |-- TurnToGoalWithBall
     |   |   `-- KickBallForward
     |   |-- ReceivePass (highest priority first, when a pass announced to it)
     |   |   |-- TakePass
     |   |   |-- InterceptPass
     |   |   `-- WaitForPass
     |   |-- LeaveBallToKeeper
     |   |-- Attacker (highest priority first, when role attacker)
     |   |   |-- OfferForPass
     |   |   |-- GoForBall (highest priority first)
     |   |   |   |-- ShootOnContact
     |   |   |   |-- CrossFromGoalLine
     |   |   |   |-- LayOffToScorer
     |   |   |   |-- KickPastOpponent
     |   |   |   `-- TakeBallToGoal
     |   |   `-- SpreadOut
     |   |-- Supporter (highest priority first, when role supporter)
     |   |   |-- KeepOffPassLine
     |   |   |-- PlayBallFirst (highest priority first, when first at the ball)
     |   |   |   |-- ShootOnContact
     |   |   |   |-- CrossFromGoalLine
     |   |   |   |-- LayOffToScorer
     |   |   |   |-- KickPastOpponent
     |   |   |   `-- TakeBallToGoal
     |   |   |-- PressBall
     |   |   |-- WaitForRebound
     |   |   |-- OfferForPass
     |   |   |-- Support
     |   |   `-- SpreadOut
     |   `-- Defender (highest priority first, when role defender, defender_left or defender_right)
     |       |-- KeepOffPassLine
     |       |-- ClearDanger
     |       |-- Tackle (highest priority first, when an opponent has the ball in the own half, this defender goal side of it)
     |       |   |-- ShootOnContact
     |       |   |-- CrossFromGoalLine
     |       |   |-- LayOffToScorer
     |       |   |-- KickPastOpponent
     |       |   `-- TakeBallToGoal
     |       |-- PlayBallFirst (highest priority first, when first at the ball)
     |       |   |-- ShootOnContact
     |       |   |-- CrossFromGoalLine
     |       |   |-- LayOffToScorer
     |       |   |-- KickPastOpponent
     |       |   `-- TakeBallToGoal
     |       |-- MarkOpponent
     |       |-- BlockShotLine
     |       `-- SpreadOut
     `-- HoldPosition
    [*] intention  [+] gained control  [-] lost control  uninvolved

Priorities in words: the referee first (stopped, ended, own set play, opponent set play, drop
ball), then normal play; in normal play the goalkeeper, then whoever has the ball (the captain),
then the receiver of an announced pass, then a field player behind a ball rolling into
the own goal leaves it to the keeper, then the role the coach assigned. A role change is
followed in the cycle it arrives (the role is the guard of its subtree).
"""

from robot_agent.behavior.strategy.params import StrategyParams, TeamStrategy
from robot_agent.behavior.strategy.root import TribotsStrategy, make_strategy
from robot_agent.behavior.strategy.situation import PlaySituation
from robot_agent.behavior.strategy.team import TeamMemory

__all__ = ["PlaySituation", "StrategyParams", "TeamMemory", "TeamStrategy", "TribotsStrategy", "make_strategy"]
