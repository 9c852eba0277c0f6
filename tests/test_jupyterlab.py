"""The README's live-notebook command, as a reader uses it: JupyterLab opens
book/explore.md as a notebook (jupytext), runs it, and the model explorer
answers a slider.

Starts ``jupyter lab`` on 127.0.0.1 (free port, random token, no browser) with
the book's JupyterLab settings (``book/_jupyterlab/overrides.json``: MyST
``.md`` files open as notebooks), in a temporary root that holds a copy of the
chapter, so nothing in the work tree is written.  Debian's Chromium drives it
through Playwright; every request to another host is blocked and fails the
test.  Skipped without Chromium unless THZUUR_REQUIRE_BROWSER=1 (conftest.py).
"""
from __future__ import annotations

import json
import os
import re
import secrets
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from setups import load_tool

CHROMIUM_ARGS = load_tool("browsercheck").CHROMIUM_ARGS

pytestmark = [pytest.mark.browser, pytest.mark.integration]

ROOT = Path(__file__).resolve().parents[1]
LAB_SETTINGS = ROOT / "book" / "_jupyterlab"  # the README command's --LabApp.app_settings_dir

# test-only user settings: every cell in the DOM (no windowing), no autosave
USER_SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
}

_EXPLORER_STATE_JS = """
async () => {
  const ro = document.querySelector('.thzuur-msee');
  if (!ro) return null;
  const box = ro.closest('.jp-OutputArea-output');
  const img = box && box.querySelector('img');
  if (!img || !img.src || !img.complete || img.naturalWidth === 0) return null;
  const buf = await (await fetch(img.src)).arrayBuffer();
  const digest = await crypto.subtle.digest('SHA-256', buf);
  const hex = Array.from(new Uint8Array(digest)).map(b => b.toString(16).padStart(2, '0')).join('');
  return {text: ro.textContent, png: hex, width: img.naturalWidth};
}
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on 127.0.0.1 over a copy of book/explore.md."""
    tmp = tmp_path_factory.mktemp("lab")
    root = tmp / "root"
    (root / "book").mkdir(parents=True)
    source = (ROOT / "book" / "explore.md").read_text()
    (root / "book" / "explore.md").write_text(source)
    user = tmp / "user-settings"
    for rel, data in USER_SETTINGS.items():
        (user / rel).parent.mkdir(parents=True, exist_ok=True)
        (user / rel).write_text(json.dumps(data))
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(tmp / "config"),
               JUPYTER_RUNTIME_DIR=str(tmp / "runtime"), JUPYTERLAB_SETTINGS_DIR=str(user),
               JUPYTERLAB_WORKSPACES_DIR=str(tmp / "workspaces"), MPLBACKEND="Agg")
    port, token = _free_port(), secrets.token_hex(16)
    log = open(tmp / "server.log", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "jupyter", "lab", "--no-browser", "--allow-root",
         "--ip=127.0.0.1", f"--port={port}", f"--IdentityProvider.token={token}",
         f"--LabApp.app_settings_dir={LAB_SETTINGS}", f"--ServerApp.root_dir={root}"],
        cwd=root, env=env, stdout=log, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    try:
        t0 = time.monotonic()
        while True:
            if proc.poll() is not None:
                pytest.fail("jupyter lab exited:\n" + (tmp / "server.log").read_text()[-3000:])
            try:
                urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2)
                break
            except OSError:
                if time.monotonic() - t0 > 120:
                    pytest.fail("jupyter lab did not answer in 120 s")
                time.sleep(0.2)
        yield {"base": base, "token": token, "root": root, "source": source}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def _msee(text: str) -> float:
    m = re.search(r"MSEE = ([0-9.]+) Mbit/J", text)
    assert m, f"no MSEE in the explorer's readout: {text!r}"
    return float(m.group(1))


def test_explore_chapter_is_live_in_jupyterlab(lab, chromium):
    from playwright.sync_api import sync_playwright

    base, token = lab["base"], lab["token"]
    outside, errors = [], []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS, headless=True)
        try:
            ctx = browser.new_context(viewport={"width": 1400, "height": 1000})

            def router(route):
                if route.request.url.startswith(base):
                    route.continue_()
                else:
                    outside.append(route.request.url)
                    route.abort("blockedbyclient")

            ctx.route("**/*", router)
            page = ctx.new_page()
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.goto(f"{base}/lab/tree/book/explore.md?token={token}", timeout=90_000)

            # jupytext + the book's settings: a notebook, not a text editor
            page.wait_for_selector(".jp-NotebookPanel .jp-Notebook .jp-CodeCell", timeout=90_000)
            assert page.locator(".jp-FileEditor").count() == 0
            # jupyterlab-myst renders the directives (no raw ```{admonition} text)
            page.wait_for_selector(".jp-MarkdownCell .myst .myst-admonition", timeout=30_000)
            first_md = page.locator(".jp-MarkdownCell .myst").first.inner_text()
            assert "{admonition}" not in first_md and ":class:" not in first_md

            page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle'], "
                                   ".jp-KernelStatus:has-text('Idle')", timeout=90_000)
            page.locator(".lm-MenuBar-itemLabel", has_text=re.compile(r"^Run$")).click()
            page.locator("li.lm-Menu-item[data-command='runmenu:run-all']").click()

            # every code cell ran ([n]: prompts, none pending) and none failed
            page.wait_for_function(
                """() => {
                  const p = [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')];
                  return p.length > 0 && p.every(e => /\\[\\d+\\]/.test(e.textContent));
                }""", timeout=240_000, polling=500)
            n_cells = page.locator(".jp-CodeCell").count()
            err_out = page.locator(".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.error']")
            assert err_out.count() == 0, err_out.first.inner_text()

            before = None
            for _ in range(120):  # the widget views render after the kernel's messages
                before = page.evaluate(_EXPLORER_STATE_JS)
                if before is not None:
                    break
                page.wait_for_timeout(250)
            assert before is not None, "the model explorer shows no readout and figure"
            page.wait_for_timeout(500)  # let late widget updates settle
            before = page.evaluate(_EXPLORER_STATE_JS)
            msee0 = _msee(before["text"])

            # drag the a_f slider of the model explorer to the right (more absorption)
            box = page.locator(".thzuur-msee").first.locator(
                "xpath=ancestor::div[contains(@class,'jp-OutputArea-output')]")
            slider = box.locator(".widget-slider", has=page.locator("label", has_text="a_f")).first
            handle = slider.locator(".noUi-handle").first
            track = slider.locator(".noUi-target, .slider").first
            handle.scroll_into_view_if_needed()
            hb, tb = handle.bounding_box(), track.bounding_box()
            x0, y = hb["x"] + hb["width"] / 2, hb["y"] + hb["height"] / 2
            page.mouse.move(x0, y)
            page.mouse.down()
            page.mouse.move(x0 + 0.3 * tb["width"], y, steps=8)
            page.mouse.up()

            # the kernel redraws: wait for a new readout and a new image (polled
            # here: wait_for_function does not await an async predicate)
            t0, after = time.monotonic(), before
            while time.monotonic() - t0 < 60 and (after is None or after["text"] == before["text"]
                                                  or after["png"] == before["png"]):
                page.wait_for_timeout(250)
                after = page.evaluate(_EXPLORER_STATE_JS)
            page.screenshot(path=str(lab["root"].parent / "after.png"))
        finally:
            browser.close()

    assert n_cells >= 5
    assert after is not None and after["width"] > 0
    msee1 = _msee(after["text"])
    assert after["png"] != before["png"], ("the figure did not change", before["text"], after["text"])
    assert msee1 < msee0, (before["text"], after["text"])  # more absorption, less secrecy
    assert not errors, errors
    assert outside == [], f"requests outside the local server: {outside[:5]}"
    # the chapter on disk is untouched (no autosave into the copy either)
    assert (lab["root"] / "book" / "explore.md").read_text() == lab["source"]
