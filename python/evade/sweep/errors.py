"""The one exception type of evade.sweep: bad input or an unusable environment.

`python3 -m evade.sweep` prints it as `evade.sweep: error: MESSAGE` and exits 2 (the house rule
for CLIs); the message names the file, field, URL or study at fault.
"""


class SweepError(Exception):
    """A user-facing error; str(e) is the whole message."""
