"""The real robot: the Stretch driver, motion capture, the fake lab and the operator console.

Only this package touches hardware libraries, and only lazily: `stretch_body` inside
`body_import.import_robot_class`, `natnet` inside `natnet.NatNetSource.start`. Importing it
needs numpy and the standard library only.

    driver.py        StretchDriver (the Driver protocol on stretch_body), StretchConfig
    body_import.py   stretch_body's import: fleet checks, one-line failures (StretchError)
    startup.py       startup and preflight checks, carrying pose, mocap wait
    mocap.py         PoseSource, TrackedBodies (velocity, yaw flips, ages), TrackedPerson
    natnet.py        NatNetSource: OptiTrack Motive over NatNet
    natnet_server.py a loopback NatNet server for tests and rehearsals
    fake.py          FakeLab (the simulated lab and person), RehearsalDriver
    fake_robot.py    FakeRobot and its devices (stretch_body's signatures)
    faults.py        --inject fault schedules and the FaultyAgent wrapper
    clock.py         MonotonicClock, VirtualClock
    session.py       build_robot_session: one robot trial around the EpisodeRunner
    console.py       the terminal operator console
"""
