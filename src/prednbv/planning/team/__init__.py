"""A team of UAVs on one shared map and prediction: the team episode (:mod:`.runner`, :func:`run_team_episode`),
each round's views (:mod:`.assign`), where agents are in time (:mod:`.airspace`) and the separation between
simultaneous motions (:mod:`.separation`)."""

from prednbv.planning.team.runner import TeamRunner, run_team_episode

__all__ = ["TeamRunner", "run_team_episode"]
