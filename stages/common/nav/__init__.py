"""The navigation domain model shared by training and the robot (numpy only; imports stay explicit).

- stimulus (``stimulus``): the fly as DeFINE moves it round its goal. ``FlySpec``, ``fly_track``,
  ``fly_seed``; the simulator draws it, ingest reconstructs it.
- observation (``observation``): what the person or robot could see. ``ViewSpec`` (field of view),
  ``Sightings`` (every fly sample, in or out of view; ``until(t)`` is causal, ``seen()`` the in-view
  ones), ``sightings_from_episode`` (training: logged pose and yaw), ``SightingStream`` (the robot:
  one detection at a time).
- belief (``belief``): hand-written estimators of where the goal is from what was seen. ``StimulusTrack``,
  ``CueSpec``, ``cue_track`` / ``cue_at`` -> ``CueTrack`` (``latest``, ``mean``, Kasa circle ``centre``).
  NOT on the learned model's path: the fitted rules (``stages.train.rules``), the ``circle`` ablation's
  reward and the robot's ``LightMemory`` use it; ``reward`` imports nothing of it (a test holds it).
- reward: the learned reward's inputs and its numpy forward.
  ``reward`` (the default kind, ``sightings``): ``SightingSpec``, ``epochs`` (decision epochs),
  ``plan_inputs`` (one plan's sightings), ``static_maps`` / ``reward_maps`` (``phi``, ``tau``, ``rho``,
  ``wall``); the torch twin is ``stages.train.sightmodel``.
  ``reward_features``: ``FeatureSpec`` (the kind, the step times, the specs; stored in the artifact) and
  the ablation kinds' inputs: ``circle`` / ``full`` from a belief ``CueTrack`` (``cue_state``,
  ``cue_inputs``), ``position`` from the cell alone (``cell_inputs``).
- plan: ``mdp``: ``Grid`` (20 cells along the room's longer side), ``MOVES`` + ``EXIT``, the feature kinds'
  names. ``policy``: ``soft_value_iteration``, ``rollout`` / ``causal_rollout`` and the exported
  artifact ``Policy`` (``load``, ``decide``, ``plan``; schema ``miracle.policy``).

What flows into what:

- learned path: stimulus -> observation (``Sightings``) -> reward (``plan_inputs`` -> ``reward_maps``)
  -> plan (``soft_value_iteration`` on the ``Grid``) -> ``Policy.decide``: stop, or the next waypoint.
- hand-written rules: stimulus -> observation -> belief (``CueTrack``) -> a rule's target cell
  (``stages.train.rules``; the ``circle`` ablation feeds the same ``CueTrack`` to ``reward_features``).

Who uses which side: training (``stages.train``) builds ``Sightings`` from the logged poses, fits the
reward (torch) and the rules, and plans with ``policy`` to score; export writes the ``Policy``. The robot
(``stages.validate_go1``) feeds its camera's detections to a ``SightingStream`` and calls
``Policy.decide`` (learned path); its ``LightMemory`` and the circle kinds' planning read ``belief``.
The simulator (``stages.simulate``) draws the ``stimulus``; its participants' perception reads ``belief``.
"""
