"""Test helper: keep the matplotlib Figure objects a module's save function
is given, by file name (the figure is still written)."""


def capture_saves(monkeypatch, module, attr: str = "save") -> dict:
    figures = {}
    save = getattr(module, attr)

    def keep(fig, path):
        figures[path.name] = fig
        return save(fig, path)
    monkeypatch.setattr(module, attr, keep)
    return figures
