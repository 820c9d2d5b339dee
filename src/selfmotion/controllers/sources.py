"""Where a preset controller comes from, what it compensates, and how fast it runs: one record per preset.

Every preset names the file it reproduces (repository, path, commit), the files that file delegates to,
who compensates gravity (the controller or the robot), and its real control rate. ``step()`` returns
the torque the arm's joints feel (what a simulator applies); ``command_torque()`` what is sent to the
robot's interface. They differ only where the robot adds a term itself: a Franka adds ``g(q)``, so a
Franka preset's ``step()`` is ``command_torque() + g(q)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

GravityBy = Literal["robot", "controller", "simulator"]


@dataclass(frozen=True)
class ControllerSource:
    """The published controller a preset reproduces.

    Attributes:
        repository: ``owner/name`` on GitHub.
        path: the file whose update function the preset is.
        commit: the commit read (40 hex digits), or the release read where the package is the source.
        delegates_to: the other files of that commit the law comes from (helpers, defaults).
        gravity_by: ``"robot"`` (the robot adds ``g``; not in the command), ``"controller"`` (in the command),
            ``"simulator"`` (the source's simulation disables gravity on the arm; not in the command).
        control_rate: the rate the source runs at, Hz (the MuJoCo engine's default for the preset).
        orientation_error: the orientation error it uses, in words.
        projector: the null-space projector, in words.
        posture_law: the null-space posture law, in words.
        compensates: what the command compensates besides the task law, in words.
    """

    repository: str
    path: str
    commit: str
    delegates_to: tuple[str, ...]
    gravity_by: GravityBy
    control_rate: float
    orientation_error: str
    projector: str
    posture_law: str
    compensates: str

    @property
    def url(self) -> str:
        """The file on GitHub at the commit read."""
        ref = self.commit if len(self.commit) == 40 else self.commit.split()[0]
        return f"https://github.com/{self.repository}/blob/{ref}/{self.path}"
