#!/usr/bin/env python3
"""The report pages lead with what decides, and a real browser renders them.

For three run folders made by the command (verify of a heavier plant with a torque limit, a
simulate with filters and faults, a campaign), `biotrack report` writes a page whose text, read
back from the HTML, carries:
  - verify: the verdict, then the margins as deployed (verify.json's margins.*.deployed, not the
    nominal ones), the wheels' authority, each corner's wheel torque as a share of the limit and
    the config's control period, all before the nominal margins;
  - simulate: the plant the run drove (its mass), the faults and the noise, before the metrics;
  - campaign: the samples' statuses (no "status ?"), the varied parameters with their
    distributions, one row per metric (not every flattened number).
Debian's chromium then renders each page headless: its DOM (--dump-dom) holds the verdict, and
its screenshot is a full-width image whose top is not blank.

usage: report_pages_test.py BINARY SOURCE_DIR WORK_DIR
Without /usr/bin/chromium (scripts/setup.sh installs it) the test fails, unless
BIOTRACK_SKIP_BROWSER=1 is set, which skips only the browser half and says so.
"""
import html.parser
import json
import os
import shutil
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402  (after the backend)


class Text(html.parser.HTMLParser):
    """The page's visible text, in order, one string per element."""

    def __init__(self):
        super().__init__()
        self.parts = []

    def handle_data(self, data):
        if data.strip():
            self.parts.append(data.strip())


def page_text(path):
    t = Text()
    with open(path) as f:
        t.feed(f.read())
    return "\n".join(t.parts)


def run(*args):
    r = subprocess.run(list(map(str, args)), capture_output=True, text=True)
    if r.returncode not in (0, 2):  # verify exits 2 on a fail verdict, still a result
        raise SystemExit("%s exited %d:\n%s" % (" ".join(map(str, args)), r.returncode, r.stderr))
    return r


def fmt(x):  # the report's number format (biotrack_report.fmt)
    return "%.4g" % x


def expect(cond, what):
    if not cond:
        raise SystemExit("FAIL: " + what)


def check_verify(binary, source, work):
    d = os.path.join(work, "verify")
    run(binary, "verify", os.path.join(source, "configs/plant/circle_heavier_plant.yaml"), "--set",
        "robot.torque_limit=20", "--disturbance-bound", "0.5,0.5", "--out", d, "-q")
    run(binary, "report", d, "-q")
    v = json.load(open(os.path.join(d, "verify.json")))
    text = page_text(os.path.join(d, "report", "report.html"))
    lead, _, rest = text.partition("Nominal margins")
    expect(rest, "the verify page has no nominal margins section")
    expect("Verdict:" in lead and v["verdict"].upper() in lead, "the verdict does not lead the page")
    for ch in ("velocity", "angular"):
        m = v["margins"][ch]
        # The premise: deployed and nominal differ here (heavier plant, torque limit).
        expect(fmt(m["deployed"]) != fmt(m["numerical"]), "deployed equals nominal: nothing tested")
        expect(fmt(m["deployed"]) in lead, "%s margin as deployed %s not in the lead" % (ch, fmt(m["deployed"])))
        expect(fmt(m["torque_authority"]) in lead, "%s torque authority not in the lead" % ch)
    for c in v["corners"]:
        expect(("%.3g %%" % (100 * c["torque_share"])) in lead, "corner %s torque share not in the lead"
               % c["corner"])
    period = v["control_period"]["dynamic_detail"]["velocity"]["period"]
    expect("the config's period" in lead and fmt(period) in lead, "the control period is not in the lead")
    return os.path.join(d, "report", "report.html"), "Verdict:"


def check_simulate(binary, source, work):
    d = os.path.join(work, "simulate")
    run(binary, "simulate", os.path.join(source, "configs/paper/estimation_faulty_asif_aesif.yaml"), "--set",
        "plant.mass=6.5", "--set", "simulation.duration=6", "--out", d, "-q")
    run(binary, "report", d, "-q")
    text = page_text(os.path.join(d, "report", "report.html"))
    lead, _, _ = text.partition("Run summary")
    expect("plant (the robot driven)" in lead and "mass 6.5" in lead, "the plant is not in the lead")
    expect("state scale fault of the pose model at 4 s" in lead, "the faults are not in the lead")
    expect("velocity noise" in lead and "pose noise" in lead, "the noise is not in the lead")
    expect("(RMSE" not in text.split("Figures:")[1].split("What ran")[0],
           "a navigation link carries a legend's text")
    return os.path.join(d, "report", "report.html"), "What ran"


def check_campaign(binary, source, work):
    d = os.path.join(work, "campaign")
    config = os.path.join(source, "configs/campaign/circle_spread.yaml")
    run(binary, "campaign", config, "--samples", 12, "--set", "simulation.duration=2", "--out", d, "-q")
    run(binary, "report", d, "-q")
    text = page_text(os.path.join(d, "report", "report.html"))
    expect("status ?" not in text and "\n?\n" not in text, "the campaign page says status ?")
    expect("12 samples: ok 12" in text, "the samples' statuses do not lead the page")
    for p, dist in (("plant.mass", "uniform [4, 6]"), ("plant.wheel_radius", "choice [0.45, 0.5, 0.55]")):
        expect(p in text and dist in text, "the varied %s (%s) is not named" % (p, dist))
    expect("metrics.ise.e1.p05" not in text, "the page lists summary.json flattened")
    expect("the campaign ran it with --set simulation.duration=2" in text,
           "the page does not say what the campaign changed in the config it names")
    return os.path.join(d, "report", "report.html"), "samples: ok"


def browser(page, want, work):
    chromium = "/usr/bin/chromium"
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
             "--user-data-dir=" + os.path.join(work, "chromium-profile")]
    dom = subprocess.run([chromium, *flags, "--dump-dom", "file://" + page], capture_output=True,
                         text=True, timeout=120)
    expect(dom.returncode == 0 and want in dom.stdout, "chromium's DOM of %s lacks %r" % (page, want))
    shot = os.path.join(work, os.path.basename(os.path.dirname(os.path.dirname(page))) + ".png")
    subprocess.run([chromium, *flags, "--window-size=1200,1600", "--screenshot=" + shot, "file://" + page],
                   capture_output=True, timeout=120)
    expect(os.path.isfile(shot), "chromium wrote no screenshot of %s" % page)
    img = matplotlib.image.imread(shot)
    expect(img.shape[1] == 1200, "the screenshot is %d px wide, not 1200" % img.shape[1])
    top = img[:400, :, :3]
    dark = (top.mean(axis=2) < 0.5).mean()
    expect(dark > 0.005, "the top of %s renders blank (%.4f dark)" % (page, dark))


def main(binary, source, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    pages = [check(binary, source, work) for check in (check_verify, check_simulate, check_campaign)]
    if not os.path.isfile("/usr/bin/chromium"):
        if os.environ.get("BIOTRACK_SKIP_BROWSER") == "1":
            print("report pages: text checked; the browser half SKIPPED (BIOTRACK_SKIP_BROWSER=1)")
            return 0
        raise SystemExit("FAIL: /usr/bin/chromium is missing (scripts/setup.sh installs Debian's chromium)")
    for page, want in pages:
        browser(page, want, work)
    print("report pages: 3 pages checked, text and browser")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
