"""A robot that the coach finds on a lossy uplink reports its state more often
(shared/link_quality.py), and a malformed report of the coach changes nothing."""

from robot_agent.coach_link import CoachClient
from shared.messages import LinkQualityMsg, dump
from shared.transport import Message


def link():
    return CoachClient(2, ("127.0.0.1", 9), "key", clock=lambda: 0.0)


def test_the_state_rate_follows_the_coachs_measure_of_the_uplink():
    cl = link()
    assert cl.state_hz(6.0) == 6.0  # nothing told yet
    cl.link.inbox.append(Message(0, "link_quality", dump(LinkQualityMsg(up_loss=0.5, inactive_after_s=1.0, quiet_limit_s=1.0)), False, 0.0))
    cl.poll()
    assert cl.state_hz(6.0) == 10.0
    cl.link.inbox.append(Message(0, "link_quality", dump(LinkQualityMsg(up_loss=0.0, inactive_after_s=1.0, quiet_limit_s=1.0)), False, 0.0))
    cl.poll()
    assert cl.state_hz(6.0) == 6.0  # the link healed


def test_a_malformed_link_report_is_counted_and_ignored():
    cl = link()
    cl.link.inbox.append(Message(0, "link_quality", {"up_loss": 3.0, "inactive_after_s": 1.0, "quiet_limit_s": 1.0}, False, 0.0))
    cl.poll()
    assert cl.malformed == 1 and cl.quality is None and cl.state_hz(6.0) == 6.0
