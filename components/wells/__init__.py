"""Real wells: the trajectory from a survey (minimum curvature), synthetic profiles,
hole sections, soft-string torque and drag, and buckling in the inclined hole.

Everything here is NumPy only (no SymPy, no SciPy); the names are imported on first
use.
"""

from bondgraph._lazy import lazy_exports

__all__ = ["Trajectory", "TrajectoryPoint", "SurveyError", "read_survey_csv",
           "vertical", "build_and_hold", "s_shape", "horizontal",
           "HoleSection", "HoleSections", "friction_at",
           "torque_and_drag", "TorqueDragResult", "drag_chart", "DragChart",
           "buckling_check", "BucklingReport"]

#: Public name -> the submodule that defines it.
_LAZY = {"Trajectory": "trajectory", "TrajectoryPoint": "trajectory",
         "SurveyError": "trajectory", "read_survey_csv": "survey",
         "vertical": "profiles", "build_and_hold": "profiles", "s_shape": "profiles",
         "horizontal": "profiles", "HoleSection": "hole", "HoleSections": "hole",
         "friction_at": "hole", "torque_and_drag": "torque_drag",
         "TorqueDragResult": "torque_drag", "drag_chart": "torque_drag",
         "DragChart": "torque_drag", "buckling_check": "buckling",
         "BucklingReport": "buckling"}

__getattr__, __dir__ = lazy_exports(globals(), _LAZY)
