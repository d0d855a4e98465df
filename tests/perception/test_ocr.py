from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
import pytest

from robotest.errors import PerceptionError
from robotest.perception.ocr import (
    OcrConfig,
    RapidOcrBackend,
    TextLine,
    TextReader,
    Word,
    _split_by_gaps,
    merge_lines,
    ocr_up_scorer,
    unsharp_mask,
    upright_votes,
)
from tests.perception.conftest import ScriptedBackend
from tests.perception.synth import FONT, render_gui


def test_real_engine_reads_rendered_words() -> None:
    """rapidocr with its bundled models, offline: both passes on a clean rendered screen."""
    gui = render_gui(size=(432, 936), seed=7)
    lines = TextReader().read_screen(gui.image)
    read = {w for line in lines for w in line.text.split()}
    expected = {w for w in gui.words if w.isalpha()}
    assert len(read & expected) >= 0.9 * len(expected), (read, expected)
    assert all(line.confidence >= 0.8 for line in lines)


def test_real_engine_reads_soft_upsampled_text() -> None:
    """As on the rig: the screen spans few photo px and the rectified image upsamples it, so its text
    is soft (with the detector at 960 px and no sharpening, 3 of 9 light and 6 of 8 dark words were
    missed on these two screens)."""
    for theme, seed in (("light", 3), ("dark", 4)):
        gui = render_gui(size=(432, 936), theme=theme, seed=seed)
        small = cv2.GaussianBlur(cv2.resize(gui.image, (120, 260), interpolation=cv2.INTER_AREA), (0, 0), 0.7)
        soft = np.asarray(cv2.resize(small, (443, 960), interpolation=cv2.INTER_LINEAR), dtype=np.uint8)
        read = {w for line in TextReader().read_screen(soft) for w in line.text.split()}
        expected = {w for w in gui.words if w.isalpha()}
        assert len(read & expected) >= 0.9 * len(expected), (theme, sorted(expected - read))


def test_real_engine_tells_an_upright_screen_from_one_turned_180_degrees() -> None:
    """The up-scorer on screens as small as the detector rectifies them (480 px long side, 12-20 px
    text lines, soft), upright and turned, both themes."""
    score = ocr_up_scorer(RapidOcrBackend())
    for theme, seed in (("light", 3), ("dark", 5), ("dark", 6)):
        gui = render_gui(size=(432, 936), theme=theme, seed=seed)
        small = cv2.resize(gui.image, (221, 480), interpolation=cv2.INTER_AREA)
        soft = np.asarray(cv2.GaussianBlur(small, (0, 0), 0.7), dtype=np.uint8)
        turned = np.ascontiguousarray(soft[::-1, ::-1])
        assert score(soft) > 0.55 and score(turned) < 0.45, theme


class _Replies(ScriptedBackend):
    """Reads each crop, then its 180-degree turn, as scripted (text, confidence) pairs."""

    def __init__(self, replies: list[tuple[str, float]]) -> None:
        super().__init__()
        self.replies = replies

    def read(self, crop: np.ndarray) -> tuple[str, float]:
        return self.replies.pop(0)


def test_crops_that_read_as_no_text_either_way_do_not_vote() -> None:
    crop = np.zeros((16, 64, 3), np.uint8)
    # a word reads better upright; an icon reads as "o" one way and as nothing the other
    replies = [("Coffee", 0.99), ("Cge", 0.59), ("o", 0.2), ("", 0.0)]
    assert upright_votes(_Replies(replies), [crop, crop]) == [pytest.approx(0.7)]
    # no crop reads as text: all of them vote, the scorer is not left without evidence
    assert upright_votes(_Replies([("o", 0.6), ("", 0.2)]), [crop]) == [pytest.approx(0.7)]
    assert upright_votes(_Replies([]), []) == []


def test_unsharp_mask_steepens_soft_edges() -> None:
    step = np.zeros((40, 40, 3), np.uint8)
    step[:, 20:] = 200
    soft = np.asarray(cv2.GaussianBlur(step, (0, 0), 2.0), dtype=np.uint8)
    sharp = unsharp_mask(soft, 3.0, 1.5)

    def slope(img: np.ndarray) -> int:
        return int(np.abs(np.diff(img[20, :, 0].astype(np.int16))).max())

    assert slope(sharp) > 1.5 * slope(soft)
    assert sharp.dtype == np.uint8 and sharp.shape == soft.shape
    assert unsharp_mask(soft, 0.0, 1.5) is soft


def test_refined_pass_rereads_doubtful_boxes_and_caches_them() -> None:
    class Doubtful(ScriptedBackend):
        def detect_and_read(self, image: np.ndarray) -> list:  # type: ignore[type-arg]
            quad = np.array([[10, 10], [90, 10], [90, 30], [10, 30]], np.float64)
            return [(quad, "Settngs", 0.85, [])]

        def read(self, crop: np.ndarray) -> tuple[str, float]:
            self.calls += 1
            return "Settings", 0.97

    backend = Doubtful()
    reader = TextReader(OcrConfig(), backend)
    image = np.full((100, 200, 3), 255, np.uint8)
    cv2.putText(image, "Settings", (12, 28), (0, 0, 0), FONT, 18)
    first = reader.read_screen(image)
    assert [line.text for line in first] == ["Settings"] and first[0].confidence == pytest.approx(0.97)
    reader.read_screen(image)
    assert backend.calls == 1  # the second frame's identical crop came from the cache


class _Refined(ScriptedBackend):
    """Reads "Hotes" at 0.895 coarsely and every refined crop as ``refined``; keeps the crops."""

    def __init__(self, refined: tuple[str, float]) -> None:
        super().__init__()
        self.refined = refined
        self.crops: list[np.ndarray] = []

    def detect_and_read(self, image: np.ndarray) -> list:  # type: ignore[type-arg]
        quad = np.array([[10, 10], [90, 10], [90, 30], [10, 30]], np.float64)
        return [(quad, "Hotes", 0.895, [])]

    def read(self, crop: np.ndarray) -> tuple[str, float]:
        self.crops.append(crop)
        return self.refined


def test_the_surer_of_the_coarse_and_the_refined_read_stands() -> None:
    image = np.full((100, 200, 3), 255, np.uint8)
    cv2.putText(image, "Notes", (12, 28), (0, 0, 0), FONT, 18)

    def read(refined: tuple[str, float]) -> list[tuple[str, float]]:
        lines = TextReader(OcrConfig(), _Refined(refined)).read_screen(image)
        return [(t.text, round(t.confidence, 3)) for t in lines]

    assert read(("Notes", 0.93)) == [("Notes", 0.93)]
    assert read(("Nates", 0.88)) == [("Hotes", 0.895)]  # sure, but less so than the coarse read
    assert read(("N", 0.5)) == [("Hotes", 0.895)]


class _TwoReads(ScriptedBackend):
    """Reads the one line it finds as ``coarse`` in the coarse pass and as ``refined`` when refined."""

    def __init__(self, coarse: tuple[str, float], refined: tuple[str, float]) -> None:
        super().__init__()
        self.coarse, self.refined = coarse, refined

    def detect_and_read(self, image: np.ndarray) -> list:  # type: ignore[type-arg]
        quad = np.array([[10, 10], [90, 10], [90, 30], [10, 30]], np.float64)
        return [(quad, *self.coarse, [])]

    def read(self, crop: np.ndarray) -> tuple[str, float]:
        return self.refined


@pytest.mark.parametrize(
    ("coarse", "refined", "read"),
    [
        (("Login", 0.93), ("Log in", 0.88), ("Log in", 0.93)),  # the coarse read, spaced as the refined
        (("Log in", 0.90), ("Login", 0.93), ("Log in", 0.93)),  # the refined read, spaced as the coarse
        (("Login", 0.93), ("Lag in", 0.88), ("Login", 0.93)),  # other letters: no word break is taken
        (("Login", 0.93), ("Log in", 0.60), ("Log in", 0.93)),  # the same letters, however unsure
    ],
)
def test_a_word_break_one_granularity_reads_in_the_same_letters_stands(
    coarse: tuple[str, float], refined: tuple[str, float], read: tuple[str, float]
) -> None:
    image = np.full((100, 200, 3), 255, np.uint8)
    cv2.putText(image, "Log in", (12, 28), (0, 0, 0), FONT, 18)
    lines = TextReader(OcrConfig(), _TwoReads(coarse, refined)).read_screen(image)
    assert [(line.text, round(line.confidence, 3)) for line in lines] == [read]
    assert [w.text for w in lines[0].words] == read[0].split()


def test_refined_crops_are_smoothed_before_they_are_upscaled() -> None:
    """A one-pixel checkerboard (a panel's pixel grid, sensor noise) is flattened, the text kept."""
    image = np.full((100, 200, 3), 255, np.uint8)
    image[::2, ::2] = image[1::2, 1::2] = 225
    cv2.putText(image, "Notes", (12, 28), (0, 0, 0), FONT, 18)
    crops = {}
    for sigma in (0.0, 1.0):
        backend = _Refined(("Notes", 0.93))
        TextReader(OcrConfig(refine_smooth_sigma_px=sigma), backend).read_screen(image)
        crops[sigma] = cv2.cvtColor(backend.crops[0], cv2.COLOR_BGR2GRAY).astype(np.float64)

    def grid(crop: np.ndarray) -> float:  # the page's spread right of the word: the pattern's strength
        return float(crop[:, -12:].std())

    assert grid(crops[1.0]) < 0.5 * grid(crops[0.0])
    assert crops[1.0].min() < 0.5 * np.median(crops[1.0])  # the strokes stay dark


def test_low_confidence_text_is_dropped() -> None:
    class Unsure(ScriptedBackend):
        def detect_and_read(self, image: np.ndarray) -> list:  # type: ignore[type-arg]
            quad = np.array([[10, 10], [90, 10], [90, 30], [10, 30]], np.float64)
            return [(quad, "blur", 0.6, [])]

        def read(self, crop: np.ndarray) -> tuple[str, float]:
            return "blur", 0.7

    assert TextReader(OcrConfig(), Unsure()).read_screen(np.full((100, 200, 3), 255, np.uint8)) == []


def test_a_box_taller_than_any_line_is_no_text() -> None:
    # a light HMI's list (bench seed 1 #56): five rows the detector boxed as one, 0.37 of the
    # screen's height, read as "hl"; a launcher's clock, 0.19 of its shorter side, is text
    class Stacked(ScriptedBackend):
        def detect_and_read(self, image: np.ndarray) -> list:  # type: ignore[type-arg]
            rows = np.array([[3, 114], [135, 114], [135, 324], [3, 324]], np.float64)
            clock = np.array([[300, 100], [660, 100], [660, 205], [300, 205]], np.float64)
            return [(rows, "hl", 0.93, []), (clock, "09:41", 0.99, [])]

    lines = TextReader(OcrConfig(), Stacked()).read_screen(np.full((562, 960, 3), 250, np.uint8))
    assert [line.text for line in lines] == ["09:41"]


def test_engine_failure_is_a_perception_error(scripted: Callable[..., ScriptedBackend]) -> None:
    reader = TextReader(OcrConfig(), scripted(fail=True))
    with pytest.raises(PerceptionError, match="OCR engine failed"):
        reader.read_screen(np.full((100, 200, 3), 255, np.uint8))


def test_wide_gaps_split_one_detected_line_into_texts() -> None:
    words = [("Cancel", (0, 0, 60, 20)), ("Done", (200, 0, 240, 20)), ("now", (246, 0, 276, 20))]
    lines = _split_by_gaps("Cancel Done now", 0.99, words, 1.2)
    assert [line.text for line in lines] == ["Cancel", "Done now"]


def test_close_boxes_on_one_row_merge() -> None:
    a = TextLine("Wi-Fi", (0, 0, 50, 20), 0.99, (Word("Wi-Fi", (0, 0, 50, 20)),))
    b = TextLine("settings", (56, 1, 120, 21), 0.95, (Word("settings", (56, 1, 120, 21)),))
    c = TextLine("Other", (0, 60, 50, 80), 0.99, ())
    merged = merge_lines([a, b, c], 0.6)
    assert [m.text for m in merged] == ["Wi-Fi settings", "Other"]
    assert merged[0].box == (0, 0, 120, 21) and merged[0].confidence == pytest.approx(0.95)


def test_a_list_row_s_icon_read_as_a_glyph_does_not_join_its_title() -> None:
    # a music row (bench seed 0 #84): its note icon, read as "5", spans the title and the subtitle
    icon = TextLine("5", (12, 370, 51, 418), 0.98, (Word("5", (12, 370, 51, 418)),))
    title = TextLine("Neon Rain", (62, 372, 190, 398), 0.97, (Word("Neon Rain", (62, 372, 190, 398)),))
    assert [m.text for m in merge_lines([icon, title], 0.6)] == ["5", "Neon Rain"]


def test_config_is_validated() -> None:
    with pytest.raises(PerceptionError, match="min_confidence"):
        OcrConfig(min_confidence=1.5)
    with pytest.raises(PerceptionError, match="det_sharpen_sigma_px"):
        OcrConfig(det_sharpen_sigma_px=-1.0)
    with pytest.raises(PerceptionError, match="det_sharpen_amount"):
        OcrConfig(det_sharpen_amount=9.0)
    with pytest.raises(PerceptionError, match="max_line_fraction"):
        OcrConfig(max_line_fraction=0.0)
    with pytest.raises(PerceptionError, match="refine_smooth_sigma_px"):
        OcrConfig(refine_smooth_sigma_px=-0.5)
