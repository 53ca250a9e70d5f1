"""An episode's signals -> its :class:`EpisodeMetrics`."""

from __future__ import annotations

import numpy as np

from dataset.quality.contact_metrics import contact_metrics
from dataset.quality.metrics import EpisodeMetrics
from dataset.quality.motion_metrics import motion_metrics
from dataset.quality.recovery_metrics import recovery_metrics
from dataset.quality.signals import EpisodeSignals
from dataset.quality.task_terms import task_terms


def episode_metrics(signals: EpisodeSignals) -> EpisodeMetrics:
    terms = task_terms(signals)
    contact = contact_metrics(signals, terms.required_force, terms.done_cue)
    motion = motion_metrics(signals)
    recovery = recovery_metrics(signals)
    offset = np.abs(signals.z_offset)
    k = int(np.argmax(offset)) if len(offset) else 0
    return EpisodeMetrics(
        episode_id=signals.episode_id,
        source=signals.source,
        file=signals.file,
        index=signals.index,
        task=signals.task,
        operator=signals.operator,
        disturbance=signals.disturbance_spec,
        complete=signals.complete,
        strict=signals.strict,
        loose=signals.loose,
        duration=float(signals.duration),
        first_contact=contact.first_contact,
        contact_time=contact.contact_time,
        peak_force=contact.peak_force,
        required_force=terms.required_force,
        required_note=terms.required_note,
        overshoot=contact.overshoot,
        hold_time=contact.hold_time,
        chatter=contact.chatter,
        jerk=motion.jerk,
        hesitations=motion.hesitations,
        hesitation_time=motion.hesitation_time,
        reflex_events=signals.reflex_events,
        disturbance_peaks=recovery.peaks,
        recovery_max=recovery.recovery_max,
        recovery_mean=recovery.recovery_mean,
        peak_offset=float(offset[k]) if len(offset) else 0.0,
        peak_offset_time=float(signals.time[k]) if len(offset) else 0.0,
    )
