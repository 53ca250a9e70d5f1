"""A Rerun layout made for contact-rich work: cameras, z profiles, 3-D tool poses, joints."""

from __future__ import annotations

import rerun.blueprint as rrb


def _series(name: str, roots: list[str], *paths: str) -> rrb.TimeSeriesView:
    contents = [f"+ /{r}/{p}" for r in roots for p in paths]
    return rrb.TimeSeriesView(name=name, origin="/", contents=contents)


def contact_blueprint(roots: list[str]) -> rrb.Blueprint:
    """The layout for one or more episodes (their z profiles overlay in the same plots)."""
    first = roots[0]
    cameras = rrb.Vertical(
        rrb.Spatial2DView(name="left", origin=f"/{first}/cameras/left"),
        rrb.Spatial2DView(name="wrist", origin=f"/{first}/cameras/wrist"),
    )
    profiles = rrb.Vertical(
        _series("z force (N, Franka sign: pressing < 0)", roots, "force/**"),
        _series("desired vs executed z (m)", roots, "pose/z_desired", "pose/z_executed"),
        _series("z offset: desired - executed (m)", roots, "pose/z_offset"),
        rrb.TextLogView(name="events", origin="/", contents=[f"+ /{r}/events" for r in roots]),
    )
    right = rrb.Vertical(
        rrb.Spatial3DView(
            name="tool poses", origin="/", contents=[f"+ /{r}/scene/**" for r in roots]
        ),
        rrb.Tabs(
            _series("joints q (rad)", roots, "joints/q"),
            _series("external joint torques (Nm)", roots, "joints/tau_ext"),
            _series("leader feedback torque (Nm)", roots, "leader/**"),
            _series("policy command vs corrected (rad), intervening", roots, "shared/**"),
            _series("disturbance: injected tool offset x y z (m)", roots, "disturbance/**"),
            rrb.TextDocumentView(name="metadata", origin=f"/{first}/metadata"),
        ),
    )
    return rrb.Blueprint(
        rrb.Horizontal(cameras, profiles, right, column_shares=[1, 2, 2]), collapse_panels=True
    )
