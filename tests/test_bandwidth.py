"""The bandwidth budget on synthetic frames: reducing pictures, pacing them, and backing
off when the terminal does not keep up."""

from __future__ import annotations

import numpy as np
import pytest

from tui_mocap.bandwidth_setting import KIB, configured_rate, default_rate, parse_bandwidth
from tui_mocap.video.bandwidth import FLAT_RUN_BYTES, RUN_BYTES, Quality, changed_ends, estimate_bytes, ladder, quantise, reduce_picture
from tui_mocap.video.budget import MIN_FPS, LinkMonitor, PictureBudget
from tui_mocap.video.halfblock import fit_cells, to_cells

COLS, ROWS = 120, 34  # the capture picture at 120x40


def textured(width: int = 640, height: int = 360, seed: int = 0) -> np.ndarray:
    """A BGR picture with detail at every scale (a hand-held shot's worth of runs)."""
    rng = np.random.default_rng(seed)
    coarse = rng.integers(0, 256, (height // 8, width // 8, 3), dtype=np.uint8)
    import cv2

    return cv2.resize(coarse, (width, height), interpolation=cv2.INTER_CUBIC)


def pan(image: np.ndarray, frame: int, speed: int = 6) -> np.ndarray:
    """The view of a camera panning ``speed`` pixels a frame across a wider scene."""
    return image[:, frame * speed: frame * speed + 320]


def full_ends(keys: np.ndarray) -> np.ndarray:
    return np.full(keys.shape[0], keys.shape[1])


def test_a_static_frame_sends_nearly_nothing_after_the_first() -> None:
    keys = to_cells(textured(), COLS, ROWS).keys
    for quality in ladder("truecolor"):
        first = reduce_picture(None, keys, quality)
        again = reduce_picture(first.keys, keys, quality)
        assert first.bytes > 10 * KIB and again.bytes == 0 and again.unchanged


def test_noise_below_the_hold_tolerance_costs_nothing() -> None:
    image = textured()
    rng = np.random.default_rng(1)
    noisy = np.clip(image.astype(np.int16) + rng.integers(-3, 4, image.shape), 0, 255).astype(np.uint8)
    quality = ladder("truecolor")[2]
    first = reduce_picture(None, to_cells(image, COLS, ROWS).keys, quality)
    second = reduce_picture(first.keys, to_cells(noisy, COLS, ROWS).keys, quality)
    assert second.bytes < 0.02 * first.bytes
    exact = reduce_picture(to_cells(image, COLS, ROWS).keys, to_cells(noisy, COLS, ROWS).keys, Quality())
    assert exact.bytes > 10 * second.bytes  # without the hold the same noise repaints most rows


def test_only_changed_rows_are_repainted_up_to_their_last_change() -> None:
    shown = np.zeros((4, 10), np.uint32)
    keys = shown.copy()
    keys[1, 3] = 7
    keys[3, [0, 8]] = 9
    assert changed_ends(shown, keys).tolist() == [0, 4, 0, 9]
    assert changed_ends(None, keys).tolist() == [10] * 4
    # Row 1: a flat run 000 (spaces) and a half block 7; row 3: 9|0000000|9.
    run, flat = RUN_BYTES["truecolor"], FLAT_RUN_BYTES["truecolor"]
    row_1, row_3 = flat + run + 3 + 3 + 8, 2 * run + flat + 3 + 7 + 3 + 8
    assert estimate_bytes(keys, changed_ends(shown, keys)) == row_1 + row_3


def test_the_estimate_follows_what_rich_writes() -> None:
    """Within 25% of the bytes of the rendered strips, both colour systems."""
    import io

    from rich.console import Console
    from rich.style import Style

    from tui_mocap.ui import halfblock_picture as halfblock
    from tui_mocap.video.halfblock import CellImage

    keys = to_cells(textured(), COLS, ROWS).keys
    for colour_system in ("truecolor", "256"):
        console = Console(file=io.StringIO(), color_system=colour_system, force_terminal=True)
        # A Style keeps the codes it was first rendered with: fresh ones for each colour system.
        halfblock._cells.clear()
        Style.parse.cache_clear()
        written = sum(len(strip.render(console).encode()) + 8 for strip in halfblock.cells_to_strips(CellImage(keys)))
        assert abs(estimate_bytes(keys, full_ends(keys), colour_system) / written - 1) < 0.2
    halfblock._cells.clear()
    Style.parse.cache_clear()


def test_every_step_down_the_ladder_costs_less_on_a_pan() -> None:
    scene = textured(1400)
    for colour_system in ("truecolor", "256"):
        costs = []
        for quality in ladder(colour_system):
            cells = fit_cells(320, 360, round(COLS * quality.scale), round(ROWS * quality.scale))
            shown, total = None, 0
            for frame in range(12):
                reduced = reduce_picture(shown, to_cells(pan(scene, frame), *cells).keys, quality, colour_system)
                shown, total = reduced.keys, total + reduced.bytes
            costs.append(total)
        assert costs[-1] < 0.2 * costs[0]
        assert all(later <= 1.05 * earlier for earlier, later in zip(costs, costs[1:])), costs


def test_quantising_keeps_black_and_white() -> None:
    white = (31 << 25) | (31 << 20) | (31 << 15) | (31 << 10) | (31 << 5) | 31
    keys = np.array([[0, 0], [white, white]], np.uint32)
    for quality in ladder("256"):
        assert quantise(keys, quality).tolist() == keys.tolist()


def simulate(budget: PictureBudget, frames, fps: float, seconds: float, cols: int = COLS, rows: int = ROWS):
    """Play ``frames(i)`` (BGR) at ``fps`` through the budget; (bytes, distinct pictures sent)."""
    shown, sent, pictures = None, 0, 0
    for index in range(int(seconds * fps)):
        now = index / fps
        if not budget.may_send(now):
            continue
        quality = budget.quality
        cells = fit_cells(320, 360, round(cols * quality.scale), round(rows * quality.scale))
        reduced = reduce_picture(shown, to_cells(frames(index), *cells).keys, quality, budget.colour_system)
        shown, sent = reduced.keys, sent + reduced.bytes
        pictures += not reduced.unchanged
        budget.spent(now, reduced.bytes)
    return sent, pictures


@pytest.mark.parametrize("colour_system", ["truecolor", "256"])
def test_a_pan_stays_under_budget_at_twelve_frames_a_second(colour_system: str) -> None:
    scene = textured(3000)
    seconds, rate = 8.0, 250 * KIB
    budget = PictureBudget(rate, colour_system)
    sent, pictures = simulate(budget, lambda i: pan(scene, i % 440), 30.0, seconds)
    assert sent <= rate * seconds + 0.25 * rate + 160 * KIB  # the budget, its burst and one first full frame
    assert pictures / seconds >= MIN_FPS
    assert budget.state().reduced and "budget 250 KiB/s" in budget.state().header()


def test_a_static_picture_keeps_full_quality_and_costs_one_frame() -> None:
    still = textured()
    budget = PictureBudget(250 * KIB, "truecolor")
    sent, pictures = simulate(budget, lambda i: still, 30.0, 3.0)
    assert pictures == 1 and budget.level == 0 and not budget.state().reduced
    assert sent == reduce_picture(None, to_cells(still, *fit_cells(320, 360, COLS, ROWS)).keys, Quality()).bytes


def test_no_budget_sends_every_frame_in_full() -> None:
    budget = PictureBudget(0)
    assert all(budget.may_send(t / 30) for t in range(90)) and budget.quality == Quality()


class SlowTerminal:
    """A writer queue drained at ``rate`` bytes/s: what the budget sees of a thin link."""

    def __init__(self, rate: float) -> None:
        self.rate = rate
        self.queue: list[int] = []  # bytes of each write not yet taken
        self.at = 0.0

    def drain(self, now: float) -> None:
        budget = self.rate * (now - self.at)
        self.at = now
        while self.queue and budget > 0:
            taken = min(budget, self.queue[0])
            self.queue[0] -= taken
            budget -= taken
            if self.queue[0] <= 0:
                self.queue.pop(0)

    @property
    def backlog_seconds(self) -> float:
        return sum(self.queue) / self.rate


def play_into(terminal: SlowTerminal, budget: PictureBudget, start: float, seconds: float, frame_bytes: int = 20 * KIB):
    """Ticks at 60/s for ``seconds``; a 20 KiB picture whenever the budget allows. Returns
    the worst backlog (in seconds of the link) after the first second."""
    worst = 0.0
    for tick in range(int(seconds * 60)):
        now = start + tick / 60
        terminal.drain(now)
        if budget.may_send(now, len(terminal.queue)):
            terminal.queue.append(frame_bytes)
            budget.spent(now, frame_bytes)
        if now - start > 1.0:
            worst = max(worst, terminal.backlog_seconds)
    return worst


def test_back_pressure_lowers_the_rate_until_the_writes_keep_up() -> None:
    terminal, budget = SlowTerminal(100 * KIB), PictureBudget(250 * KIB, "256")
    worst = play_into(terminal, budget, 0.0, 10.0)
    assert worst < 0.5  # a key typed now reaches the screen within half a second
    assert budget.link is not None and budget.link.rate < 150 * KIB
    assert "picture reduced: link ~" in budget.state().header()


def test_the_rate_comes_back_when_the_link_does() -> None:
    terminal, budget = SlowTerminal(60 * KIB), PictureBudget(250 * KIB, "256")
    play_into(terminal, budget, 0.0, 6.0)
    low = budget.effective_rate
    terminal.rate = 10_000 * KIB
    play_into(terminal, budget, 6.0, 20.0)
    assert low < 100 * KIB and budget.effective_rate == 250 * KIB


def test_a_short_burst_of_backlog_is_not_a_slow_link() -> None:
    link = LinkMonitor(250 * KIB)
    # Held while it lasts, but the rate stays: a terminal that keeps up drains it at once.
    assert link.observe(0.0, 2) and not link.observe(0.05, 0) and link.observe(0.1, 1)
    assert link.rate == 250 * KIB and not link.congested
    assert link.observe(0.12, 1) and link.observe(0.3, 1)
    assert link.congested and link.rate < 250 * KIB


def test_settings_of_the_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    assert parse_bandwidth("250k") == 250 * KIB and parse_bandwidth("2M") == 2 * KIB * KIB
    assert parse_bandwidth(" 100 KiB/s ") == 100 * KIB and parse_bandwidth("off") == 0
    for bad in ("fast", "250q", "-5k", "1k"):
        with pytest.raises(ValueError, match="bandwidth"):
            parse_bandwidth(bad)
    monkeypatch.delenv("TUI_MOCAP_BANDWIDTH", raising=False)
    assert configured_rate(None, 80, 24) == default_rate(80, 24) == 100 * KIB
    monkeypatch.setenv("TUI_MOCAP_BANDWIDTH", "64k")
    assert configured_rate(None, 80, 24) == 64 * KIB and configured_rate("off", 80, 24) == 0


def test_playing_starts_at_the_step_the_full_picture_predicts() -> None:
    budget = PictureBudget(250 * KIB, "truecolor")
    budget.full_picture(300 * KIB)  # a 200x60 terminal's hand-held frame
    fps = [250 / (300 * quality.cost) for quality in budget.steps]
    assert budget.level > 0 and fps[budget.level] >= MIN_FPS > fps[budget.level - 1]
    budget.full_picture(12 * KIB)
    assert budget.level == 0
