"""Real vibration recordings as users bring them: CWRU and MFPT MATLAB files, CSV, NPZ and WAV,
each with its shaft's angle at every sample and what its data set knows of it."""

from .cwru import CWRU_RECORDS, rig_bearings
from .files import read_recording
from .formats import READERS
from .recording import (Recording, RecordingError, RecordingLabel, SensorBearing,
                        angle_from_rpm, angle_from_tachometer)

__all__ = ["CWRU_RECORDS", "READERS", "Recording", "RecordingError", "RecordingLabel",
           "SensorBearing", "angle_from_rpm", "angle_from_tachometer", "read_recording",
           "rig_bearings"]
