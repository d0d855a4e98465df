"""Text recognition: a wrapper over rapidocr (PP-OCR models bundled in the pinned wheel, no download)
that turns any engine failure into :class:`PerceptionError`, and the paper's two-granularity
extraction: a coarse detect+recognise pass over the screen, a refined recognition-only pass per text
box on an upscaled crop, confidence filtering and word merging by gaps.
"""

from __future__ import annotations

import hashlib
import logging
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from robotest.errors import PerceptionError
from robotest.perception._image import BgrImage, as_bgr

Box = tuple[int, int, int, int]  # x0, y0, x1, y1 in px of the image read


@dataclass(frozen=True, slots=True)
class OcrConfig:
    min_confidence: float = 0.8  # the paper's threshold
    # The rectified screen is the phone's 300-500 photo px upsampled to 960: its text is soft. The DB
    # detector finds soft text better at half that size and after unsharp masking (measured on the
    # accuracy bench's truth-rectified screens, 100 photos: truth ink boxes of legible text covered
    # by a detected box 0.85 at 960 unsharpened, 0.90 at 480, 0.97 at 480 sharpened; detection time
    # about a quarter). Only detection sees the smaller image: text is read from full-size crops.
    det_limit_side_len: int = 480
    det_sharpen_sigma_px: float = 3.0  # unsharp-mask radius in px of the screen read; 0 = off
    det_sharpen_amount: float = 1.5  # unsharp-mask strength (1.5 = add 1.5x the detail)
    refine_below: float = 0.95  # boxes read less confidently than this get the refined pass
    refine_height_px: int = 48  # the recogniser's input height: crops are scaled to it
    # A refined crop is smoothed before it is upscaled: at the scale of a photo pixel the rectified
    # screen carries sensor noise, JPEG blocks and the panel's pixel grid, which the recogniser reads
    # as strokes ("Bettings", "Travel plian"). On the accuracy bench's truth-rectified screens (two
    # seeds, 400 photos, 799 legible words) 1.0 px reads 7 words more and 1 fewer than unsmoothed.
    refine_smooth_sigma_px: float = 1.0
    # of the screen's shorter side: no line is taller (a launcher's clock is 0.19); a read box that
    # is holds several lines the detector boxed as one, garbled into a word or two ("hl" over a list)
    max_line_fraction: float = 0.3
    split_gap_lines: float = 1.2  # a gap wider than this many line heights separates two texts
    merge_gap_lines: float = 0.6  # boxes on one line closer than this many line heights join
    cache_size: int = 512  # recognised crops remembered by appearance
    threads: int = 2

    def __post_init__(self) -> None:
        if not 0 <= self.min_confidence <= 1:
            raise PerceptionError(f"OcrConfig.min_confidence must be in 0..1, got {self.min_confidence}")
        if not 32 <= self.det_limit_side_len <= 4096:
            raise PerceptionError(
                f"OcrConfig.det_limit_side_len must be in 32..4096, got {self.det_limit_side_len}"
            )
        if not 0 <= self.det_sharpen_sigma_px <= 20 or not 0 <= self.det_sharpen_amount <= 5:
            raise PerceptionError(
                "OcrConfig: det_sharpen_sigma_px must be in 0..20 and det_sharpen_amount in 0..5, got "
                f"{self.det_sharpen_sigma_px} and {self.det_sharpen_amount}"
            )
        if self.refine_height_px < 16 or self.split_gap_lines <= 0 or self.merge_gap_lines < 0:
            raise PerceptionError(
                "OcrConfig: refine_height_px >= 16, split_gap_lines > 0, merge_gap_lines >= 0"
            )
        if not 0 < self.max_line_fraction <= 1:
            raise PerceptionError(
                f"OcrConfig.max_line_fraction must be in (0, 1], got {self.max_line_fraction}"
            )
        if not 0 <= self.refine_smooth_sigma_px <= 5:
            raise PerceptionError(
                f"OcrConfig.refine_smooth_sigma_px must be in 0..5, got {self.refine_smooth_sigma_px}"
            )
        if self.cache_size < 0 or self.threads < 1:
            raise PerceptionError("OcrConfig: cache_size >= 0 and threads >= 1")


@dataclass(frozen=True, slots=True)
class Word:
    text: str
    box: Box


@dataclass(frozen=True, slots=True)
class TextLine:
    """One text widget: words merged by their gaps."""

    text: str
    box: Box
    confidence: float
    words: tuple[Word, ...]


class OcrBackend(Protocol):
    """What the extractor needs of an OCR engine (tests substitute failing or fake ones)."""

    def detect_and_read(
        self, image: BgrImage
    ) -> list[tuple[NDArray[np.float64], str, float, list[tuple[str, Box]]]]:
        """Coarse pass: (4x2 box, text, confidence, word boxes) per text line."""
        ...

    def read(self, crop: BgrImage) -> tuple[str, float]:
        """Recognition only, one text line."""
        ...


class RapidOcrBackend:
    """rapidocr 3.10 with its bundled models. Its per-call flags are sticky, so every call passes
    ``use_det``/``use_cls``/``use_rec`` explicitly."""

    def __init__(self, config: OcrConfig | None = None) -> None:
        self.config = config or OcrConfig()
        self._engine: Any = None
        self._lock = threading.Lock()

    def _get(self) -> Any:
        if self._engine is None:
            try:
                from rapidocr import RapidOCR

                logging.getLogger("RapidOCR").setLevel(logging.ERROR)
                self._engine = RapidOCR(
                    params={
                        "Det.limit_type": "max",
                        "Det.limit_side_len": self.config.det_limit_side_len,
                        "Global.use_cls": False,
                        "Global.log_level": "error",
                        "EngineConfig.onnxruntime.intra_op_num_threads": self.config.threads,
                        "EngineConfig.onnxruntime.inter_op_num_threads": 1,
                    }
                )
            except Exception as err:  # any import/model failure: the recorder must keep running
                raise PerceptionError(f"cannot start the OCR engine (rapidocr): {err}") from err
        return self._engine

    def _call(self, image: BgrImage, **flags: bool) -> Any:
        engine = self._get()
        try:
            with self._lock:
                return engine(image, **flags)
        except Exception as err:  # engine internals (onnxruntime, shapes): surface as a typed error
            raise PerceptionError(
                f"the OCR engine failed on a {image.shape[1]}x{image.shape[0]} image: {err}"
            ) from err

    def detect_and_read(
        self, image: BgrImage
    ) -> list[tuple[NDArray[np.float64], str, float, list[tuple[str, Box]]]]:
        image = unsharp_mask(image, self.config.det_sharpen_sigma_px, self.config.det_sharpen_amount)
        out = self._call(image, use_det=True, use_cls=False, use_rec=True, return_word_box=True)
        boxes = getattr(out, "boxes", None)
        txts = getattr(out, "txts", None)
        scores = getattr(out, "scores", None)
        if boxes is None or txts is None or scores is None:
            return []
        word_results = getattr(out, "word_results", ()) or ()
        lines = []
        for i, (box, text, score) in enumerate(zip(boxes, txts, scores, strict=False)):
            words: list[tuple[str, Box]] = []
            if i < len(word_results):
                for item in word_results[i]:
                    if isinstance(item, tuple) and len(item) == 3 and item[2] is not None:
                        pts = np.asarray(item[2], np.float64)
                        words.append((str(item[0]), _bounds(pts)))
            lines.append((np.asarray(box, np.float64), str(text), float(score), words))
        return lines

    def read(self, crop: BgrImage) -> tuple[str, float]:
        out = self._call(crop, use_det=False, use_cls=False, use_rec=True, return_word_box=False)
        txts = getattr(out, "txts", None)
        scores = getattr(out, "scores", None)
        if not txts or not scores:
            return "", 0.0
        return str(txts[0]), float(scores[0])


def unsharp_mask(image: BgrImage, sigma_px: float, amount: float) -> BgrImage:
    """``image`` with its detail (image minus its Gaussian blur) amplified by ``amount``."""
    if sigma_px <= 0 or amount <= 0:
        return image
    blurred = cv2.GaussianBlur(image, (0, 0), sigma_px)
    return np.asarray(cv2.addWeighted(image, 1.0 + amount, blurred, -amount, 0.0), dtype=np.uint8)


def _bounds(points: NDArray[np.float64]) -> Box:
    return (
        int(np.floor(points[:, 0].min())),
        int(np.floor(points[:, 1].min())),
        int(np.ceil(points[:, 0].max())),
        int(np.ceil(points[:, 1].max())),
    )


def _crop_key(crop: BgrImage) -> bytes:
    """Appearance key of a text crop: equal for re-photographs of the same text (coarse, quantised)."""
    grey = cv2.cvtColor(crop, cv2.COLOR_BGR2GRAY)
    small = cv2.resize(grey, (48, 12), interpolation=cv2.INTER_AREA).astype(np.int16)
    bits = (small > small.mean()).tobytes()
    aspect = round(4 * crop.shape[1] / max(1, crop.shape[0]))
    return hashlib.blake2b(bits + bytes([min(255, aspect)]), digest_size=12).digest()


class TextReader:
    """Two-granularity OCR over a rectified screen; remembers crops it has read (re-photographs of
    the same text are not recognised twice)."""

    def __init__(self, config: OcrConfig | None = None, backend: OcrBackend | None = None) -> None:
        self.config = config or OcrConfig()
        self.backend: OcrBackend = backend or RapidOcrBackend(self.config)
        self._cache: OrderedDict[bytes, tuple[str, float]] = OrderedDict()

    def read_screen(self, screen: BgrImage, region: Box | None = None) -> list[TextLine]:
        """Text widgets in ``screen`` (or only in ``region`` of it), boxes in screen px."""
        image = as_bgr(screen, "rectified screen", min_side=8)
        tallest = self.config.max_line_fraction * min(image.shape[:2])
        ox, oy = 0, 0
        if region is not None:
            x0, y0, x1, y1 = _clip_box(region, image.shape[1], image.shape[0])
            if x1 - x0 < 8 or y1 - y0 < 8:
                return []
            image, ox, oy = np.ascontiguousarray(image[y0:y1, x0:x1]), x0, y0
        lines: list[TextLine] = []
        for quad, text, score, words in self.backend.detect_and_read(image):
            box = _bounds(quad)
            if box[3] - box[1] > tallest:
                continue
            refined_text, refined_score = text, score
            if score < self.config.refine_below:
                # the surer of the two granularities stands: where the refined read is less sure
                # than the coarse one it is more often wrong than right ("Now paying" at 0.867 over
                # "Now playing" at 0.919; 400 bench photos' truth-rectified screens: 7 words more
                # read and 2 fewer than taking every sure refined read)
                finer = self._refine(image, box)
                if self._sure(*finer) and finer[1] > score:
                    refined_text, refined_score = finer
                refined_text = _with_word_breaks(refined_text, (text, finer[0]))
            if not self._sure(refined_text, refined_score):
                continue
            word_boxes = (
                words
                if words and " ".join(w for w, _ in words) == refined_text
                else _even_words(refined_text, box)
            )
            lines.extend(_split_by_gaps(refined_text, refined_score, word_boxes, self.config.split_gap_lines))
        merged = merge_lines(lines, self.config.merge_gap_lines)
        if ox or oy:
            merged = [_shift(line, ox, oy) for line in merged]
        return merged

    def _sure(self, text: str, score: float) -> bool:
        """A read worth keeping: some text, at least as confident as ``min_confidence``."""
        return score >= self.config.min_confidence and bool(text.strip())

    def _refine(self, image: BgrImage, box: Box) -> tuple[str, float]:
        x0, y0, x1, y1 = box
        pad = max(2, (y1 - y0) // 6)
        x0, y0, x1, y1 = _clip_box((x0 - pad, y0 - pad, x1 + pad, y1 + pad), image.shape[1], image.shape[0])
        crop = image[y0:y1, x0:x1]
        if crop.shape[0] < 4 or crop.shape[1] < 4:
            return "", 0.0
        if self.config.refine_smooth_sigma_px > 0:
            crop = np.asarray(cv2.GaussianBlur(crop, (0, 0), self.config.refine_smooth_sigma_px), np.uint8)
        scale = self.config.refine_height_px / crop.shape[0]
        crop = np.asarray(
            cv2.resize(
                crop,
                (max(8, round(crop.shape[1] * scale)), self.config.refine_height_px),
                interpolation=cv2.INTER_CUBIC,
            ),
            dtype=np.uint8,
        )
        key = _crop_key(crop)
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        result = self.backend.read(np.ascontiguousarray(crop))
        if self.config.cache_size:
            self._cache[key] = result
            while len(self._cache) > self.config.cache_size:
                self._cache.popitem(last=False)
        return result


def _with_word_breaks(text: str, reads: tuple[str, ...]) -> str:
    """``text`` spaced as the read of the same letters that breaks it into the most words: between
    two words of small text the gap is a px or two, which one scale's resampling closes and the
    other's keeps ("Login" read coarsely at 0.93, "Log in" refined at 0.88)."""
    letters = text.replace(" ", "")
    alike = [read for read in reads if read.replace(" ", "") == letters]
    return max([text, *alike], key=lambda read: len(read.split()))


def _clip_box(box: Box, width: int, height: int) -> Box:
    x0, y0, x1, y1 = box
    return max(0, x0), max(0, y0), min(width, x1), min(height, y1)


def _shift(line: TextLine, dx: int, dy: int) -> TextLine:
    def mv(b: Box) -> Box:
        return b[0] + dx, b[1] + dy, b[2] + dx, b[3] + dy

    return TextLine(
        line.text, mv(line.box), line.confidence, tuple(Word(w.text, mv(w.box)) for w in line.words)
    )


def _even_words(text: str, box: Box) -> list[tuple[str, Box]]:
    """Word boxes by character count when the engine gave none (recognition-only results)."""
    tokens = text.split()
    if not tokens:
        return []
    x0, y0, x1, y1 = box
    total = len(text)
    out, pos = [], 0
    for token in tokens:
        start = text.index(token, pos)
        pos = start + len(token)
        out.append((token, (x0 + (x1 - x0) * start // total, y0, x0 + (x1 - x0) * pos // total, y1)))
    return out


def _split_by_gaps(
    text: str, score: float, words: list[tuple[str, Box]], split_gap_lines: float
) -> list[TextLine]:
    """One detected line may hold several texts (``Cancel      Done``): split where the gap between
    words is much wider than a line height; words with ordinary gaps stay one text."""
    if not words:
        return []
    words = sorted(words, key=lambda w: w[1][0])
    height = float(np.median([b[3] - b[1] for _, b in words]))
    groups: list[list[tuple[str, Box]]] = [[words[0]]]
    for word in words[1:]:
        gap = word[1][0] - groups[-1][-1][1][2]
        if gap > split_gap_lines * height:
            groups.append([word])
        else:
            groups[-1].append(word)
    if len(groups) == 1:
        return [_line_of(text, score, groups[0])]
    return [_line_of(" ".join(w for w, _ in g), score, g) for g in groups]


def _line_of(text: str, score: float, words: list[tuple[str, Box]]) -> TextLine:
    boxes = np.array([b for _, b in words])
    box = (int(boxes[:, 0].min()), int(boxes[:, 1].min()), int(boxes[:, 2].max()), int(boxes[:, 3].max()))
    return TextLine(text, box, score, tuple(Word(w, b) for w, b in words))


MERGE_HEIGHT_RATIO = 1.5  # the pieces of one text line are about as tall; an icon beside a title is taller


def merge_lines(lines: list[TextLine], merge_gap_lines: float) -> list[TextLine]:
    """Join boxes of one text the detector split: same row (vertical overlap > 60 %), about as tall
    (a list row's icon read as a glyph, as tall as its title and subtitle, is not its title's),
    horizontal gap below ``merge_gap_lines`` line heights."""
    ordered = sorted(lines, key=lambda t: (t.box[1], t.box[0]))
    out: list[TextLine] = []
    for line in ordered:
        for i, prev in enumerate(out):
            heights = (prev.box[3] - prev.box[1], line.box[3] - line.box[1])
            h = min(heights)
            overlap = min(prev.box[3], line.box[3]) - max(prev.box[1], line.box[1])
            gap = line.box[0] - prev.box[2]
            similar = max(heights) <= MERGE_HEIGHT_RATIO * h
            if h > 0 and similar and overlap > 0.6 * h and -0.2 * h <= gap <= merge_gap_lines * h:
                words = prev.words + line.words
                out[i] = TextLine(
                    f"{prev.text} {line.text}",
                    (
                        min(prev.box[0], line.box[0]),
                        min(prev.box[1], line.box[1]),
                        max(prev.box[2], line.box[2]),
                        max(prev.box[3], line.box[3]),
                    ),
                    min(prev.confidence, line.confidence),
                    words,
                )
                break
        else:
            out.append(line)
    return out


def text_line_crops(screen: BgrImage, limit: int = 5) -> list[BgrImage]:
    """Crops that look like horizontal text lines (for the orientation check), largest first."""
    grey = cv2.cvtColor(screen, cv2.COLOR_BGR2GRAY)
    grad = cv2.morphologyEx(grey, cv2.MORPH_GRADIENT, np.ones((3, 3), np.uint8))
    _, binary = cv2.threshold(grad, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    h, w = grey.shape
    joined = cv2.morphologyEx(
        binary, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_RECT, (max(3, w // 40), 1))
    )
    _, _, stats, _ = cv2.connectedComponentsWithStats(joined)
    boxes = []
    for x, y, bw, bh, area in stats[1:]:
        if bh >= 8 and bw >= 2.5 * bh and bh < h // 8 and bw < 0.95 * w and area > 0.3 * bw * bh:
            boxes.append((int(bw * bh), int(x), int(y), int(bw), int(bh)))
    boxes.sort(reverse=True)
    crops = []
    for _, x, y, bw, bh in boxes[:limit]:
        pad = bh // 4
        crops.append(
            np.ascontiguousarray(screen[max(0, y - pad) : y + bh + pad, max(0, x - pad) : x + bw + pad])
        )
    return crops


_MIN_VOTING_CHARS = 3  # a crop read as fewer characters both ways is an icon or the arm, not text


def upright_votes(backend: OcrBackend, crops: list[BgrImage]) -> list[float]:
    """Per text-line crop, 0..1: how much better it reads as it is than turned 180 degrees (0.5 =
    no difference). Upright text reads with more confidence than the same crop upside down; crops
    that read as too few characters either way do not vote unless no crop reads as text."""
    votes, voters = [], []
    for crop in crops:
        text, upright = backend.read(crop)
        flipped_text, flipped = backend.read(np.ascontiguousarray(crop[::-1, ::-1]))
        vote = 0.5 + 0.5 * float(np.clip(upright - flipped, -1.0, 1.0))
        votes.append(vote)
        if max(len(text.strip()), len(flipped_text.strip())) >= _MIN_VOTING_CHARS:
            voters.append(vote)
    return voters or votes


def ocr_up_scorer(backend: OcrBackend) -> Any:
    """An up-scorer for screen recognition: the median upright vote of a few text-line crops.
    rapidocr's orientation classifier is not asked: on the 12-20 px lines of a rectified screen it
    called 93 of 320 upright bench screens upside down, the recogniser's confidence 23."""

    def score(rectified: BgrImage) -> float:
        crops = text_line_crops(rectified)
        try:
            votes = upright_votes(backend, crops)
        except PerceptionError:
            return 0.5
        return float(np.median(votes)) if votes else 0.5

    return score
