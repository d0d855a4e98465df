import numpy as np

from robotest.recorder.settle import SettleDetector, SettleParams

MS = 1_000_000


def noisy(base: np.ndarray, rng: np.random.Generator, sigma: float = 6.0) -> np.ndarray:
    noise = rng.normal(0, sigma, base.shape)
    return np.clip(base.astype(np.float64) + noise, 0, 255).astype(np.uint8)


def desk(box_offset: int = 0, ticked: bool = False) -> np.ndarray:
    image = np.full((360, 640, 3), 40, np.uint8)
    image[100:260, 150:350] = 220  # the screen
    image[100:260, 150 + box_offset : 170 + box_offset] = 90  # a panel sliding in during a transition
    if ticked:
        image[200:206, 300:306] = 0  # a small response: a ticked box
    return image


def feed_all(detector: SettleDetector, images: list[np.ndarray], interval_ms: int = 200) -> list[bool]:
    rng = np.random.default_rng(0)
    return [detector.feed(noisy(im, rng), i * interval_ms * MS) for i, im in enumerate(images)]


def test_no_response_ends_the_wait_after_the_response_window() -> None:
    verdicts = feed_all(SettleDetector(SettleParams()), [desk()] * 7)
    assert verdicts.index(True) == 5  # 1 s window at 200 ms a photo


def test_a_moving_transition_is_followed_until_it_has_stopped() -> None:
    images = [desk(0), desk(0), desk(40), desk(80), desk(120), desk(120), desk(120), desk(120)]
    verdicts = feed_all(SettleDetector(SettleParams()), images)
    assert verdicts.index(True) == 6  # two agreeing pairs after the last move


def test_a_small_response_on_the_screen_is_a_change_and_noise_is_not() -> None:
    screen = (150, 100, 350, 260)
    ticked = SettleDetector(SettleParams(), region=screen)
    feed_all(ticked, [desk(), desk(ticked=True), desk(ticked=True), desk(ticked=True)])
    still = SettleDetector(SettleParams(), region=screen)
    feed_all(still, [desk()] * 6)
    assert ticked.changing and not still.changing
