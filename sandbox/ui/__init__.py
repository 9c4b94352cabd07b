"""Drawing for the interactive sandbox and the replay viewer (pygame only below this package).

`camera` maps metres to pixels, `render` draws a scene and a tick, `overlays` and `model_map`
show what the robot believes and plans, `hud` lays out the side panel, the help and the banners.
`live` holds the app's trials, `frames` decides what reaches the display and times each frame.
"""
