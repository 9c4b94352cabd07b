"""The VRNN baseline (the paper's third condition): Ng et al.'s learned path predictor, read
from the authors' released checkpoint and tracked by MPPI, in numpy.

Modules: `checkpoint` (a restricted reader of the PyTorch zip checkpoint), `network` (the
batched sampler), `sim` (the model's pixel map, the 9-dim states and their history),
`reference` (the release's pipeline, stage by stage) and `agent` (`VrnnAgent`, its settings
and the registry factory). The checkpoint itself is never part of this package: the user
downloads it and names it with `--set vrnn.checkpoint=PATH` or `$COTRANSPORT_VRNN_CHECKPOINT`.
"""
