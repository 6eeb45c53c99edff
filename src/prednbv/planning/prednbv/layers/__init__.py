"""The robust Pred-NBV's layers, each with its own state, a few options and a named result: calibration
(:mod:`.trust`), the map's gain (:mod:`.map_gain`), the patient stop (:mod:`.quiet`), the consensus stop
(:mod:`.consensus`). :class:`~prednbv.planning.prednbv.robust.PredNBVPlanner` composes them."""
