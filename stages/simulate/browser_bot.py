"""Browser bots: the simulator's participants playing ``miracle collect``'s page in headless Chromium.

A bot goes the way a person goes: it opens the page, fills in the consent and details form, reads each
message and presses Space, and in every trial presses and releases the arrow keys (real key events through
the Chrome DevTools Protocol) as the simulator's participant models decide, at the participant's own
decision rate (``tick_s``), from what the page shows: the body's pose and input axes, and where the flies
are. The page moves the body with DeFINE's locomotion and logs the frames; the server checks and writes them.
Nothing here writes a session file.

The participant models are the simulator's (:mod:`stages.simulate.participant`, ``controller``, ``mind``
where present), called through their public functions only; :class:`_Agent` is the one place that knows
their signatures, and it accepts both the goal-given models (a plan with its belief) and the seeing ones
(a :class:`~stages.simulate.mind.Mind` that looks at the flies each tick).
"""

from __future__ import annotations

import asyncio
import dataclasses
import importlib
import inspect
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from stages.common.browser import BrowserError, Page, launch
from stages.simulate.controller import Controller
from stages.simulate.motion import Body
from stages.simulate.participant import Traits, TrialContext, plan_trial
from stages.simulate.people import participant_details, study_ppids

__all__ = ["BotConfig", "BotResult", "play", "run_bots"]

_KEYS = {"forward": "ArrowUp", "left": "ArrowLeft", "right": "ArrowRight"}
_PAGE_KEYS = {"forward": "up", "left": "left", "right": "right"}  # the page's names for the held keys
_STATE = "window.miracle.state()"
_NEXT_SCREEN = f"(() => {{ let s = {_STATE}; return ['consent', 'saving'].includes(s.screen) ? null : s }})()"


@dataclass(frozen=True)
class BotConfig:
    """``bots`` sessions at ``url``, ``tabs`` at a time; ``screenshots``: a PNG of the start of each bot's
    first trial of each block (``bot01_block1.png``: the view into the room before any key is pressed)."""

    url: str
    bots: int = field(
        default=0, metadata={"help": "play N sessions with simulated participants, then exit", "metavar": "N"}
    )
    seed: int = 0
    tabs: int = 2
    width: int = 480
    height: int = 300
    screenshots: Path | None = field(
        default=None,
        metadata={"help": "save a PNG of each bot's first trial of each block", "metavar": "DIR"},
    )
    trial_timeout_s: float = 300.0


@dataclass(frozen=True)
class BotResult:
    """What the bots played."""

    sessions: int
    trials: int
    seconds: float
    screenshots: tuple[Path, ...]


class _SeenFly:
    """A fly as the bot sees it on the page: the position the page drew at the latest frame."""

    def __init__(self) -> None:
        self.xz: tuple[float, float] = (math.nan, math.nan)

    def position(self, _t: float) -> tuple[float, float]:
        return self.xz


@dataclass
class _Person:
    """One bot's participant: traits, memory and history across the session's trials."""

    traits: Traits
    rng: np.random.Generator
    n_training: int
    memory: Any = None
    previous_goal: int | None = None
    trials_done: int = 0


def _draw_traits(rng: np.random.Generator, n_goals: int) -> Traits:
    draw: Any = Traits.draw  # the goal-given models take the number of goals, the seeing ones do not
    traits: Traits = draw(rng, n_goals) if "n_goals" in inspect.signature(draw).parameters else draw(rng)
    return traits


def _new_memory() -> Any:
    try:
        perception = importlib.import_module("stages.simulate.perception")
    except ImportError:
        return None
    return perception.Memory()


def _context(**known: Any) -> TrialContext:
    """A :class:`TrialContext` from what the page presents (fields the model does not take are left out)."""
    names = {f.name for f in dataclasses.fields(TrialContext)}
    try:
        return TrialContext(**{k: v for k, v in known.items() if k in names})
    except TypeError as err:
        msg = f"the simulator's TrialContext changed ({err}); update stages/simulate/browser_bot.py"
        raise BrowserError(msg) from err


class _Agent:
    """One participant's decisions in one trial: look (when the model sees), think, press keys."""

    def __init__(self, person: _Person, page_state: dict[str, Any], room: dict[str, Any]) -> None:
        spec, rng = page_state["trial"], person.rng
        goals = tuple((float(g[0]), float(g[1])) for g in page_state["goals"])
        self.flies = [_SeenFly() for _ in page_state["flies"]]
        self.see(page_state)
        own = self._own_goal(person, spec, goals)
        training = bool(spec["training"])
        test_index = person.trials_done - person.n_training
        ctx = _context(
            start=tuple(float(v) for v in spec["start"]),
            goals=goals,
            goal_index=own,
            trials_done=person.trials_done,
            fly_radius=float(spec["fly_radius"]),
            fly_speed=float(room["fly"]["fly_speed"]),
            start_time=float(page_state["t"]),
            walls=bool(spec["walls"]),
            novelty=0.0 if training else 0.25 * math.exp(-test_index / 3.0),
            half=float(room["room_size"][0]) / 2.0,
            fog=not training and bool(room.get("use_fog_in_test", False)),
        )
        self.person, self.goal = person, own
        self.plan = plan_trial(ctx, person.traits, rng)
        self.ctrl = Controller(self.plan, person.traits, ctx.start_time, rng, half=ctx.half)
        self.mind = self._mind(ctx, own if len(self.flies) == len(goals) else 0, rng)

    def _own_goal(self, person: _Person, spec: dict[str, Any], goals: tuple[tuple[float, float], ...]) -> int:
        """With a fly at every goal (training): mostly the goal of the last trial, as the simulator's people
        choose; with one fly (the test block): the goal it circles, as seen on the page."""
        rng = person.rng
        if not self.flies:
            msg = f"bot: trial {spec['trial_num']} shows no fly"
            raise BrowserError(msg)
        if len(self.flies) == 1 and len(goals) > 1:
            return self._nearest(goals, self.flies[0].xz)
        if person.previous_goal is not None and rng.random() < 0.7:
            return person.previous_goal
        return int(rng.integers(len(goals)))

    @staticmethod
    def _nearest(goals: tuple[tuple[float, float], ...], xz: tuple[float, float]) -> int:
        return min(range(len(goals)), key=lambda i: math.hypot(goals[i][0] - xz[0], goals[i][1] - xz[1]))

    def _mind(self, ctx: TrialContext, own_fly: int, rng: np.random.Generator) -> Any:
        try:
            mind_module = importlib.import_module("stages.simulate.mind")
        except ImportError:
            return None  # the goal-given models: the plan holds the belief
        first = getattr(self.plan, "other_fly_first", False) and len(self.flies) > 1
        follow = ((own_fly + 1) % len(self.flies), own_fly) if first else (own_fly,)
        memory = self.person.memory if self.person.memory is not None else _new_memory()
        self.person.memory = memory
        flies = tuple(self.flies)
        return mind_module.Mind(
            self.plan, flies=flies, follow=follow, memory=memory, t0=ctx.start_time, rng=rng, half=ctx.half
        )

    def see(self, page_state: dict[str, Any]) -> None:
        for fly, xz in zip(self.flies, page_state["flies"], strict=False):
            fly.xz = (float(xz[0]), float(xz[1]))

    def decide(self, page_state: dict[str, Any]) -> tuple[int, int, bool]:
        """Keys to hold until the next tick: forward (0/1), turn (-1/0/+1), end."""
        self.see(page_state)
        s = page_state
        body = Body(float(s["x"]), float(s["z"]), float(s["yaw"]), float(s["axis_v"]), float(s["axis_h"]))
        t = float(s["t"])
        if self.mind is not None:
            belief = self.mind.update(t, body)
            if hasattr(self.mind, "provisional"):  # a belief formed before the fly was watched long enough
                self.ctrl.retarget(belief, self.mind.ready(t), body, provisional=self.mind.provisional)
            else:
                self.ctrl.retarget(belief, self.mind.ready(t), body)
        forward, turn, end = self.ctrl.decide(t, body)
        return int(forward), int(turn), bool(end)

    def finish(self) -> None:
        """After the trial: remember where the goal seemed to be, count the trial."""
        person = self.person
        belief = getattr(self.mind, "belief", None)
        seen = bool(getattr(self.mind, "ts", ()))  # a belief from what was seen, not from memory alone
        if belief is not None and seen and person.memory is not None:
            person.memory.remember(belief)
        person.previous_goal = self.goal
        person.trials_done += 1


async def _hold(page: Page, held: set[str], wanted: dict[str, bool]) -> None:
    """Press or release each key whose state on the page (``held``, as the page reports it) is not wanted;
    a key the page let go of (it clears them when its window loses focus) is pressed again."""
    for name, down in wanted.items():
        if (_PAGE_KEYS[name] in held) != down:
            await page.key(_KEYS[name], down=down)


async def _play_trial(page: Page, agent: _Agent, config: BotConfig, shot: Path | None) -> int:
    """Press keys until the page leaves the trial; return the number of logged frames."""
    tick = agent.person.traits.tick_s
    started = time.monotonic()
    frames = 0
    while True:
        state = await page.evaluate(_STATE)
        if state["screen"] != "trial":
            break
        frames = int(state["frames"])
        if shot is not None and frames > 0:  # the start pose, as the participant first sees the room
            shot.write_bytes(await page.screenshot())
            shot = None
        forward, turn, end = agent.decide(state)
        await _hold(page, set(state["keys"]), {"forward": forward == 1, "left": turn < 0, "right": turn > 0})
        if end:
            await page.tap("Space")
        if time.monotonic() - started > config.trial_timeout_s:
            msg = f"bot: trial {state['trial']['trial_num']} did not end within {config.trial_timeout_s:g} s"
            raise BrowserError(msg)
        await asyncio.sleep(tick * float(agent.person.rng.uniform(0.8, 1.25)))
    for name in _KEYS.values():  # the page ignores releases of keys it does not hold
        await page.key(name, down=False)
    agent.finish()
    return frames


_FILL = """(() => {{
  const v = {values};
  for (const [id, value] of Object.entries(v)) document.getElementById(id).value = value;
  document.getElementById('agree').checked = true;
  document.getElementById('begin').click();
  return true;
}})()"""


async def _fill_form(page: Page, ppid: str, rng: np.random.Generator) -> None:
    details = participant_details(ppid, rng)
    values = {"ppid": ppid, **{k: details[k] for k in ("age", "gender", "degree", "background")}}
    for key in ("gender", "degree"):  # the form's "Prefer not to say", which the page stores as ""
        values[key] = values[key] or "prefer-not"
    await page.evaluate(_FILL.format(values=json.dumps(values)), user_gesture=True)


async def _session(browser: Any, config: BotConfig, index: int, ppid: str, rng: np.random.Generator) -> int:
    """One bot's whole session; return its trials."""
    page = await browser.new_page(config.url, width=config.width, height=config.height)
    await page.wait_for(f"window.miracle && {_STATE}.ready && {_STATE}.screen === 'consent'")
    cfg = await page.evaluate("fetch('/api/config').then(r => r.json())")
    person = _Person(_draw_traits(rng, len(cfg["goals"])), rng, int(cfg["n_training"]), memory=_new_memory())
    await asyncio.sleep(float(rng.uniform(0.2, 0.6)))
    await _fill_form(page, ppid, rng)
    trials = 0
    shot_blocks: set[int] = set()
    while True:
        state = await page.wait_for(_NEXT_SCREEN)
        screen = state["screen"]
        if screen == "trial":
            agent = _Agent(person, state, cfg)
            block = int(state["trial"]["block_num"])
            shot = None
            if config.screenshots is not None and block not in shot_blocks:
                shot_blocks.add(block)
                shot = config.screenshots / f"bot{index + 1:02d}_block{block}.png"
            await _play_trial(page, agent, config, shot)
            trials += 1
        elif screen == "error":
            text = await page.evaluate("document.getElementById('message').innerText")
            msg = f"bot {index + 1}: the page stopped: {' '.join(text.split())[:200]}"
            raise BrowserError(msg)
        elif screen == "message":
            await asyncio.sleep(float(rng.uniform(0.2, 0.5)))
            await page.tap("Space")
            await page.wait_for(f"{_STATE}.seq !== {int(state['seq'])}")
        elif screen == "final":
            break
    await page.evaluate(
        f"(() => {{ document.getElementById('nickname').value = 'bot {index + 1}';"
        " document.getElementById('nickname-form').requestSubmit(); return true; })()"
    )
    await page.wait_for("document.getElementById('nickname-form').classList.contains('hidden')")
    await page.close()
    return trials


async def play(config: BotConfig) -> BotResult:
    """Run ``config.bots`` sessions against a running ``miracle collect`` server; deterministic choices
    for ``config.seed`` (the page's timing is the browser's)."""
    if config.bots < 1:
        msg = f"--bots {config.bots}: must be at least 1"
        raise BrowserError(msg)
    started = time.monotonic()
    seeds = np.random.SeedSequence(config.seed).spawn(config.bots + 1)
    ppids = study_ppids(config.bots, np.random.default_rng(seeds[0]))
    if config.screenshots is not None:
        config.screenshots.mkdir(parents=True, exist_ok=True)
    gate = asyncio.Semaphore(max(1, config.tabs))
    async with launch() as browser:

        async def one(i: int) -> int:
            async with gate:
                return await _session(browser, config, i, ppids[i], np.random.default_rng(seeds[i + 1]))

        async with asyncio.TaskGroup() as group:  # one bot failing stops the others
            tasks = [group.create_task(one(i)) for i in range(config.bots)]
        trials = [task.result() for task in tasks]
    shots = tuple(sorted(config.screenshots.glob("bot*_block*.png"))) if config.screenshots else ()
    return BotResult(config.bots, sum(trials), time.monotonic() - started, shots)


def run_bots(config: BotConfig) -> BotResult:
    """:func:`play` from synchronous code."""
    return asyncio.run(play(config))
