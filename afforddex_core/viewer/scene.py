"""The viewer's scene on a viser server: the cloud coloured by affordance (inferno), the selected grasp as the
hand's mesh (the others as faint surface points), a grasp selector and the sentence in the side panel."""

from __future__ import annotations

import threading

import numpy as np
import torch
import viser

from afforddex_core.hand.model import HandModel
from afforddex_core.viewer.colours import affordance_colours
from afforddex_core.viewer.plan_file import PlanView

HAND_COLOUR = (60, 200, 90)


class PlanScene:
    """Shows one PlanView at a time on `server`; `show` replaces it (live updates)."""

    def __init__(self, server: viser.ViserServer, hand: HandModel) -> None:
        self.server, self.hand = server, hand
        self.lock = threading.Lock()
        self.plan: PlanView | None = None
        self.handles: dict[str, object] = {}  # grasp scene nodes, removed when a new plan has fewer
        server.scene.add_grid("/table", width=1.0, height=1.0, cell_size=0.05, section_size=0.25)
        self.info = server.gui.add_markdown("waiting for a plan")
        self.selector = server.gui.add_dropdown("grasp", ["-"], initial_value="-")
        self.others = server.gui.add_checkbox("show the other grasps", False)
        self.selector.on_update(lambda _: self._draw_grasps())
        self.others.on_update(lambda _: self._draw_grasps())

    def show(self, plan: PlanView) -> None:
        # no lock is held while the GUI changes: a change runs the selector's callback on viser's thread,
        # which draws the grasps under the lock
        self.plan = plan
        self.server.scene.add_point_cloud("/scene/cloud", plan.points, affordance_colours(plan.affordance),
                                          point_size=0.004, point_shape="circle")
        options = ([f"{i + 1}" for i in range(len(plan.scores))] if plan.hand_points else
                   [f"{i + 1}: score {s:.3f}" for i, s in enumerate(plan.scores)]) or ["-"]
        above = float((plan.affordance >= 0.5).mean()) if len(plan.affordance) else 0.0
        self.info.content = (f"**{plan.sentence or 'plan'}**  \n{len(plan.points)} points ({100 * above:.0f} % with "
                             f"affordance >= 0.5), {len(plan.scores)} grasps")
        centre = plan.points.mean(0) if len(plan.points) else np.zeros(3)
        self.server.initial_camera.position = tuple(float(v) for v in centre + np.array([-0.35, -0.35, 0.3]))
        self.server.initial_camera.look_at = tuple(float(v) for v in centre)
        for client in self.server.get_clients().values():
            client.camera.position, client.camera.look_at = self.server.initial_camera.position, tuple(centre)
        self.selector.options = options
        self.selector.value = options[0]
        self._draw_grasps()

    def selected(self) -> int:
        value = self.selector.value
        return int(value.split(":")[0]) - 1 if value and value != "-" else -1

    def _draw_grasps(self) -> None:
        with self.lock:
            plan = self.plan
            if plan is None:
                return
            for handle in self.handles.values():
                handle.remove()
            self.handles.clear()
            pick = self.selected()
            for i in range(len(plan.scores)):
                if plan.hand_points:  # live: the markers' points, the selected one in the hand's colour
                    self.handles[f"/grasps/{i}"] = self.server.scene.add_point_cloud(
                        f"/grasps/{i}", plan.hand_points[i], HAND_COLOUR if i == pick else (150, 150, 170),
                        point_size=0.003, visible=i == pick or bool(self.others.value))
                    continue
                pose = self.hand.forward(torch.tensor(plan.rotations[i:i + 1], dtype=self.hand.dtype),
                                         torch.tensor(plan.translations[i:i + 1], dtype=self.hand.dtype),
                                         torch.tensor(plan.joints[i:i + 1], dtype=self.hand.dtype))
                if i == pick:
                    mesh = self.hand.mesh(pose)
                    self.handles["/grasps/selected"] = self.server.scene.add_mesh_simple(
                        "/grasps/selected", mesh.vertices, mesh.faces, color=HAND_COLOUR, opacity=0.9)
                points = self.hand.surface_points(pose)[0][0].detach().numpy()
                self.handles[f"/grasps/{i}"] = self.server.scene.add_point_cloud(
                    f"/grasps/{i}", points, (150, 150, 170), point_size=0.002,
                    visible=bool(self.others.value) and i != pick)
