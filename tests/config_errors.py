"""The one-line message of a config the loader refuses, shared by the config tests."""
import pytest

from vibroopt.config import ConfigError, load_config


def error_of(write_config, data, name="bad.yaml"):
    """The problem part of the one-line ``ConfigError`` that loading ``data`` raises."""
    path = write_config(data, name)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert "\n" not in message, message
    assert message.startswith(f"{path}: "), message
    return message[len(f"{path}: "):]
