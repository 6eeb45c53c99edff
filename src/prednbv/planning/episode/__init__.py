"""The episode: its settings (:class:`EpisodeConfig`), the loop (:func:`run_episode`, :class:`EpisodeRunner`) and
the record it writes (:class:`EpisodeRecord`, :class:`StepRecord`)."""

from prednbv.planning.episode.config import START_POLICIES, EpisodeConfig
from prednbv.planning.episode.loop import EpisodeRunner, episode_seeds, run_episode
from prednbv.planning.episode.record import RECORD_SCHEMA, EpisodeRecord, StepRecord

__all__ = ["START_POLICIES", "EpisodeConfig", "EpisodeRunner", "episode_seeds", "run_episode", "RECORD_SCHEMA",
           "EpisodeRecord", "StepRecord"]
