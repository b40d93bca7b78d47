"""Writing figures: a PNG is written next to its destination and renamed over it, so a reader
never sees a half-written file and a failed run keeps the previous one."""
import os


def save_png(fig, out, dpi=110):
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=dpi)
    os.replace(tmp, out)
