import numpy as np

from robotest.recorder.settle import SettleDetector, SettleParams


def noisy(base: np.ndarray, rng: np.random.Generator, sigma: float = 6.0) -> np.ndarray:
    noise = rng.normal(0, sigma, base.shape)
    return np.clip(base.astype(np.float64) + noise, 0, 255).astype(np.uint8)


def screen(offset: int) -> np.ndarray:
    image = np.full((360, 640, 3), 40, np.uint8)
    image[100:260, 150 + offset : 350 + offset] = 220  # a panel sliding in during a transition
    return image


def test_sensor_noise_alone_counts_as_settled() -> None:
    rng = np.random.default_rng(0)
    detector = SettleDetector(SettleParams())
    assert not detector.feed(noisy(screen(0), rng))
    assert detector.feed(noisy(screen(0), rng))
    assert detector.last_difference < 1.5


def test_a_moving_transition_is_not_settled_until_it_stops() -> None:
    rng = np.random.default_rng(1)
    detector = SettleDetector(SettleParams())
    verdicts = [detector.feed(noisy(screen(offset), rng)) for offset in (0, 30, 60, 90, 90)]
    assert verdicts == [False, False, False, False, True]
