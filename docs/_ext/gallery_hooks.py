"""sphinx-gallery hooks of the halfcar_isd docs (named by string in conf.py, so that the
configuration stays picklable and Sphinx can cache it)."""


def keep_figures_open(gallery_conf, fname, when):
    """Examples may close a figure once saved; keep it open so that the gallery shows it.

    While an example runs, ``plt.close(fig)`` does nothing; ``plt.close("all")`` (the
    gallery's own, after each block) still closes everything.
    """
    import matplotlib.pyplot as plt

    if when == "before":
        real = plt.__dict__.setdefault("_gallery_real_close", plt.close)

        def close(fig=None):
            if isinstance(fig, str) and fig == "all":
                real("all")

        plt.close = close
    elif "_gallery_real_close" in plt.__dict__:
        plt.close = plt.__dict__.pop("_gallery_real_close")
