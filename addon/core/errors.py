"""Exceptions the core raises for bad input. Front ends turn them into one clear message."""


class LafalError(Exception):
    """Base class: the message is a sentence meant for the user."""


class LafalInputError(LafalError, ValueError):
    """The text (or timings) cannot be spoken: empty, nothing speakable, malformed."""


class LafalDataError(LafalError):
    """A data table or user lexicon is malformed."""


class LafalAudioError(LafalError):
    """A recording cannot be read or does not fit its text."""
