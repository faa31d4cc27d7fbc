"""The panel's widgets on a real viser server (no browser): what they report and show."""

import pytest
import viser

from dapf import layers
from dapf.browser import free_port
from dapf.panel import LAYER_PRESETS, Panel, preset_layers


class Events:
    """Records the panel's reports (every PanelEvents / ReplayControls method)."""

    def __init__(self):
        self.calls = []

    def __getattr__(self, name):
        return lambda *args, **kwargs: self.calls.append((name, args)) or True


@pytest.fixture
def panel():
    server = viser.ViserServer(port=free_port(), verbose=False)
    shown = []
    events = Events()
    try:
        yield Panel(server.gui, events, ["u_trap"], on_layers=shown.append, on_camera=lambda preset: None,
                    on_presentation=lambda on: None, replay=events), events, shown
    finally:
        server.stop()


def test_the_obstacle_box_and_its_slider_agree(panel):
    p, events, _ = panel
    p.n_obstacles.value = 915  # typed into the slider's box: past its range
    assert p.n_obstacles.value == 200
    p.n_obstacles.value = 120
    assert p.n_obstacles.value == 120


def test_the_show_presets_name_registered_layers():
    assert set(LAYER_PRESETS) == {"classic vs DAPF", "the method", "everything"}
    assert preset_layers("classic vs DAPF") == ["surface", "classic", "tight"]
    assert preset_layers("the method") == ["surface", "dapf", "pruned", "tight"]
    assert preset_layers("everything") == list(layers.toggles())
    for name in LAYER_PRESETS:
        assert layers.check(preset_layers(name)) == preset_layers(name)
