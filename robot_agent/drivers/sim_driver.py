"""The drivers and controller component for the simulator (paper 3.1): talks to the simulated
motor board over UDP and hosts the camera driver.

- `write` turns a DriveCommand (robot-frame velocities) into wheel speed set points with the
  holonomic kinematics (scaled so that no wheel exceeds its limit) and sends them with the kick
  and dribbler commands;
- sensor frames arrive asynchronously and are kept newest-first; `read` turns one into
  SensorData: odometry from the encoders by the forward kinematics, and the camera image the
  camera driver renders from the frame's camera truth. This is the only place where simulator
  truth exists on the robot, and it never leaves the camera driver.
"""

from __future__ import annotations

import asyncio
import logging
from typing import Any

from robot_agent.interfaces import DriveCommand, Odometry, SensorData
from shared.kinematics import KINEMATICS
from shared.simlink import MotorCommand, SensorFrame
from shared.transport import Address, SecureEndpoint, open_endpoint
from shared.wire import Datagram, Kind, key_bytes

log = logging.getLogger(__name__)

MAX_WHEEL_SPEED = 85.0  # rad/s the motor board can reach with margin (3 m/s in every direction)


class _Endpoint(SecureEndpoint):
    def __init__(self, owner: "SimDrivers", key: bytes) -> None:
        super().__init__(key, sender_id=owner.sender_id, clock=owner.clock, accepted_senders=range(0, 1))
        self.owner = owner

    def on_datagram(self, dg: Datagram, addr: Address) -> None:
        if dg.kind != Kind.SENSOR_FRAME:
            raise ValueError(f"unexpected datagram kind {dg.kind}")
        self.owner._on_frame(SensorFrame.from_dict(dg.payload))


class SimDrivers:
    def __init__(self, team: str, number: int, sim_addr: Address, key: str, camera: Any, clock: Any, host: str = "127.0.0.1") -> None:
        self.team, self.number = team, number
        self.sender_id = (0 if team == "blue" else 16) + number
        self.sim_addr = sim_addr
        self.camera = camera
        self.clock = clock
        self.host = host
        self.endpoint = _Endpoint(self, key_bytes(key))
        self.latest: SensorFrame | None = None
        self.frames = 0
        self.frames_skipped = 0  # frames replaced by a newer one before the loop took them
        self._taken_step = -1
        self.frames_since_hello = 0
        self._transport: asyncio.DatagramTransport | None = None
        self._hello_task: asyncio.Task | None = None
        # lock-step: called with each new frame right from the socket callback (no task switch)
        self.on_frame: Any = None

    async def start(self) -> None:
        self._transport, addr = await open_endpoint(self.endpoint, self.host, 0)
        log.info("%s %d drivers on udp %s:%d -> sim %s:%d", self.team, self.number, addr[0], addr[1], *self.sim_addr)
        self._hello_task = asyncio.create_task(self._hello())

    async def _hello(self) -> None:
        """Tell the simulator where we are until its frames arrive (and again if they stop)."""
        while True:
            if self.latest is None or self.frames_since_hello == 0:
                self._send(MotorCommand(self.team, self.number, -1))
            self.frames_since_hello = 0
            await asyncio.sleep(0.2)

    def _on_frame(self, frame: SensorFrame) -> None:
        if self.latest is not None and frame.step <= self.latest.step:
            return  # older than what we have
        if self.latest is not None and self.latest.step > self._taken_step:
            self.frames_skipped += 1
        self.latest = frame
        self.frames += 1
        self.frames_since_hello += 1
        self.clock.update(frame.time)
        if self.on_frame is not None:
            self.on_frame(self.take())

    def take(self) -> SensorFrame | None:
        """The newest frame (real time: the loop takes it at the start of a cycle)."""
        f = self.latest
        if f is not None:
            self._taken_step = f.step
        return f

    def read(self, frame: SensorFrame) -> SensorData:
        vx, vy, om = KINEMATICS.forward(frame.wheel_speed)
        odo = Odometry(frame.encoder_time, frame.wheel_speed, frame.current, vx, vy, om)
        image = self.camera.capture(frame.camera) if frame.camera is not None else None
        return SensorData(frame.step, frame.time, odo, image)

    def write(self, cmd: DriveCommand, step: int) -> None:
        vx, vy, om = KINEMATICS.limit(cmd.vx, cmd.vy, cmd.omega, MAX_WHEEL_SPEED)
        wheels = KINEMATICS.inverse(vx, vy, om)
        self._send(MotorCommand(self.team, self.number, step, "speed", wheels, cmd.kick, min(max(cmd.kick_speed, 0.0), 7.0), cmd.dribbler))

    def _send(self, mc: MotorCommand) -> None:
        self.endpoint.send_to(self.endpoint.pack(Kind.MOTOR_COMMAND, mc.to_dict()), self.sim_addr)

    def close(self) -> None:
        if self._hello_task is not None:
            self._hello_task.cancel()
        if self._transport is not None:
            self._transport.close()
