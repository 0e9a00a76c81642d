"""A plain server-rendered results page: the scenario list, and one scenario's summary,
plots and download links. No front-end build, no CDN, no script."""

from __future__ import annotations

from html import escape

from fastapi import APIRouter
from fastapi.responses import HTMLResponse

from service.api.deps import PrincipalDep, StoreDep
from service.store import ResultsNotReady
from service.summary import SummaryPublic
from workers.mission import series

router = APIRouter(tags=["results page"], include_in_schema=False)

_STYLE = """body{font:15px/1.4 system-ui,sans-serif;margin:2rem;color:#222;max-width:1280px}
table{border-collapse:collapse;margin:1rem 0}td,th{border:1px solid #ccc;padding:.3rem .6rem;
text-align:right}th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}
img{max-width:100%;border:1px solid #ddd;margin:.5rem 0}a{color:#0b5cad}
.bar{display:inline-block;width:8rem;height:.7rem;background:#eee;vertical-align:middle}
.bar>span{display:block;height:100%;background:#3b82f6}"""


# The pages load nothing but their own images and links, run no script and are never framed.
SECURITY_HEADERS = {
    "Content-Security-Policy": (
        "default-src 'none'; img-src 'self'; style-src 'unsafe-inline'; "
        "frame-ancestors 'none'; base-uri 'none'; form-action 'self'"
    ),
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "no-referrer",
}


def _page(title: str, body: str) -> HTMLResponse:
    return HTMLResponse(
        f"<!doctype html><html lang=en><head><meta charset=utf-8>"
        f"<title>{escape(title)}</title><style>{_STYLE}</style></head>"
        f"<body>{body}</body></html>",
        headers=SECURITY_HEADERS,
    )


@router.get("/", response_class=HTMLResponse)
def index(store: StoreDep, principal: PrincipalDep) -> HTMLResponse:
    page = store.scenarios.page(status=None, limit=200, cursor=None, owner=principal.owner_filter)
    rows = "".join(
        f"<tr><td><a href='/ui/scenarios/{s.id}'>{escape(s.name)}</a></td>"
        f"<td>{s.status}</td><td><span class=bar><span style='width:{s.progress * 100:.0f}%'>"
        f"</span></span> {s.progress * 100:.0f}%</td>"
        f"<td>{s.created_at:%Y-%m-%d %H:%M:%S}Z</td></tr>"
        for s in page.data
    )
    return _page(
        "LunarBeam scenarios",
        "<h1>LunarBeam scenarios</h1><p><a href='/docs'>API "
        "documentation</a></p><table id=scenarios><tr><th>scenario</th><th>status</th>"
        f"<th>progress</th><th>created (UTC)</th></tr>{rows}</table>",
    )


def _summary_table(summary: SummaryPublic) -> str:
    a = summary.access
    margin = a.min_best_elevation_deg
    head = (
        f"<table id=access><tr><th>samples</th><th>access rate</th><th>LoS loss (min)</th>"
        f"<th>longest outage (min)</th><th>handovers</th><th>margin: lowest best elevation "
        f"(°)</th></tr><tr><td>{summary.samples}"
        f"</td><td>{a.access_rate:.4f}</td><td>{a.los_loss_minutes:.0f}</td>"
        f"<td>{a.longest_outage_minutes:.0f}</td><td>{summary.handovers}</td>"
        f"<td>{'–' if margin is None else f'{margin:.2f}'}</td></tr>"
        "</table>"
    )
    rows = "".join(
        f"<tr><td>{panel}</td><td>{p.mean_harvested_power_w:.2f}</td>"
        f"<td>{p.mean_efficiency:.4f}</td><td>{p.min_efficiency_linked:.4f}</td>"
        f"<td>{p.max_efficiency_linked:.4f}</td><td>{p.energy_wh / 1000:.1f}</td></tr>"
        for panel, p in summary.panels.items()
    )
    return head + (
        "<table id=summary><tr><th>panel</th><th>mean power (W)</th><th>mean "
        "efficiency</th><th>min efficiency linked</th><th>max efficiency linked</th>"
        f"<th>energy (kWh)</th></tr>{rows}</table>"
    )


@router.get("/ui/scenarios/{scenario_id}", response_class=HTMLResponse)
def scenario_page(scenario_id: str, store: StoreDep, principal: PrincipalDep) -> HTMLResponse:
    s = store.scenarios.get(scenario_id, principal.owner_filter)
    api = f"/v1/scenarios/{s.id}"
    head = (
        f"<p><a href='/'>all scenarios</a></p><h1>{escape(s.name)}</h1><p>status "
        f"<b>{s.status}</b>, stage {escape(s.stage)}, progress {s.progress * 100:.0f}%"
        + (f" — {escape(s.error)}" if s.error else "")
        + "</p>"
    )
    try:
        summary, fields = store.results.summary(s.id)
    except ResultsNotReady:
        return _page(
            s.name,
            head + "<p>Results appear here when the scenario has succeeded; reload the page.</p>",
        )
    plots = ["power", "visibility", "access"] + (["soc"] if series.SOC in fields else [])
    images = "".join(f"<h2>{p}</h2><img alt='{p} plot' src='{api}/plots/{p}.png'>" for p in plots)
    links = (
        f"<p>Downloads: <a href='{api}/summary'>summary (JSON)</a> · "
        f"<a href='{api}/timeseries'>time series (JSON)</a> · "
        f"<a href='{api}/timeseries?format=csv'>time series (CSV)</a> · "
        f"<a href='{api}/access'>access windows (JSON)</a>, "
        f"<a href='{api}/access?format=csv'>(CSV)</a> · "
        f"<a href='{api}/schedule'>beaming schedule (JSON)</a>, "
        f"<a href='{api}/schedule?format=csv'>(CSV)</a> · ephemeris of satellite 1: "
        f"<a href='{api}/satellites/1/ephemeris'>JSON</a>, "
        f"<a href='{api}/satellites/1/ephemeris?format=oem'>CCSDS OEM</a> · "
        f"<a href='{api}/ephemeris.bsp'>SPICE SPK kernel</a> · "
        f"<a href='{api}/scene.czml'>CZML scene</a> · "
        f"<a href='{api}/bundle.zip'>everything (zip)</a></p>"
    )
    return _page(s.name, head + _summary_table(summary) + links + images)
