"""Real vibration recordings: the CWRU bearing data set and generic files (CSV, NPZ, WAV),
each with its shaft's angle at every sample."""

from .cwru import CWRU_FS, CWRU_RECORDS, read_cwru
from .files import read_recording
from .recording import Recording, RecordingError, angle_from_rpm, angle_from_tachometer

__all__ = ["CWRU_FS", "CWRU_RECORDS", "Recording", "RecordingError", "angle_from_rpm",
           "angle_from_tachometer", "read_cwru", "read_recording"]
