"""Pilots with participants: the study file (protocol), the session file, the questionnaires,
running a participant's protocol (the window and `--auto` share it) and the pilot's analysis.
The window itself is `sandbox.ui.pilot` (pygame lives in the UI only)."""
