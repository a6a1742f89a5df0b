// The Sugarcoat dashboard: renders /api/ data, then follows the WebSocket /api/ws.
// Plain DOM (textContent only for data); no external library.
"use strict";
(function () {
  const S = {
    token: new URLSearchParams(location.hash.slice(1)).get("token") ||
           sessionStorage.getItem("sugar-token") || "",
    states: {}, firings: {}, info: {}, topics: {}, current: null, allowed: false,
    results: {}, params: {}, logs: {}, logMax: 100,
  };
  if (S.token) sessionStorage.setItem("sugar-token", S.token);
  const $ = (sel, root) => (root || document).querySelector(sel);
  const el = (tag, attrs, ...kids) => {
    const n = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") n.className = v;
      else if (k === "text") n.textContent = v;
      else if (k.startsWith("on")) n.addEventListener(k.slice(2), v);
      else n.setAttribute(k, v);
    }
    for (const kid of kids) if (kid != null) n.append(kid);
    return n;
  };
  const headers = (json) => {
    const h = json ? {"Content-Type": "application/json"} : {};
    if (S.token) h["Authorization"] = "Bearer " + S.token;
    return h;
  };
  async function api(method, path, body) {
    const opts = {method, headers: headers(body !== undefined)};
    opts.body = body !== undefined ? JSON.stringify(body) : (method === "GET" ? undefined : "");
    const res = await fetch(path, opts);
    let data = null;
    try { data = await res.json(); } catch (e) { data = null; }
    if (!res.ok) return {ok: false, error: (data && data.detail) || res.statusText};
    return data;
  }
  const enc = encodeURIComponent;
  const short = (v) => {
    const t = JSON.stringify(v, (k, x) => typeof x === "number" && !Number.isInteger(x)
      ? Number(x.toPrecision(6)) : x);
    return t && t.length > 300 ? t.slice(0, 300) + "…" : t;
  };

  // --- systems ---------------------------------------------------------------------
  function renderSystems() {
    const nav = $("#systems");
    nav.replaceChildren();
    const names = Object.keys(S.states).sort();
    for (const n of names)
      nav.append(el("button", {class: n === S.current ? "on" : "", text: n,
        "data-system": n, onclick: () => select(n)}));
    $("#empty").hidden = names.length > 0;
    $("#system").hidden = !S.current;
    if (!S.current && names.length) select(names[0]);
  }
  async function select(name) {
    S.current = name;
    renderSystems();
    if (!S.info[name]) {
      S.info[name] = await api("GET", `/api/systems/${enc(name)}`) || {};
    }
    renderGraph(); renderComponents(); renderDetails(); renderEvents(); renderTopics();
    const topics = await api("GET", `/api/systems/${enc(name)}/topics`);
    if (Array.isArray(topics)) for (const t of topics) S.topics[name + " " + t.topic] = t;
    renderTopics();
    const params = await api("GET", `/api/systems/${enc(name)}/params`);
    if (params && !("ok" in params)) {
      for (const [c, v] of Object.entries(params)) setParams(name, c, v);
    }
    const lines = await api("GET", `/api/systems/${enc(name)}/logs`);
    if (Array.isArray(lines)) {
      S.logs[name] = {};
      addLogs(name, lines);
      renderLogs();
    }
  }
  const comps = (name) => {
    const out = [];
    for (const st of Object.values(S.states[name] || {})) out.push(...st.components);
    return out;
  };

  // --- graph -----------------------------------------------------------------------
  const COLORS = {active: "#c9ecd5", inactive: "#f6e7b0", unconfigured: "#e3e6ea",
                  transition: "#cfe0f7", down: "#f5c6c2", finalized: "#f5c6c2"};
  function renderGraph() {
    const info = S.info[S.current] || {}, g = info.graph || {}, box = $("#graph");
    $("#graph-note").textContent = info.error || g.error || "";
    if (box.dataset.system !== S.current) {
      box.dataset.system = S.current;
      if (g.svg) box.innerHTML = g.svg.slice(g.svg.indexOf("<svg"));
      else box.replaceChildren(el("pre", {text: g.mermaid || g.dot || ""}));
    }
    colourGraph();
  }
  function colourGraph() {
    const box = $("#graph");
    for (const c of comps(S.current)) {
      for (const node of box.querySelectorAll("g.node")) {
        const title = node.querySelector("title");
        if (!title || title.textContent !== "c:" + c.name) continue;
        node.dataset.state = c.lifecycle_state;
        const shape = node.querySelector("polygon, ellipse, path");
        if (shape) {
          shape.setAttribute("fill", COLORS[c.lifecycle_state] || "#ffffff");
          shape.setAttribute("stroke", c.health === "healthy" ? "#1d232b" : "#d0453a");
          shape.setAttribute("stroke-width", c.health === "healthy" ? "1" : "3");
        }
      }
    }
  }

  // --- components ------------------------------------------------------------------
  function renderComponents() {
    const body = $("#components tbody"), name = S.current;
    const hosts = S.states[name] || {};
    const first = Object.values(hosts)[0];
    $("#sysinfo").textContent = first ? `${first.mode} mode · ${Object.keys(hosts).join(", ")}`
      + ` · ${first.phase} · ${first.file}` : "";
    body.replaceChildren();
    for (const c of comps(name)) {
      // a node not named as its component (an included front_battery is /front/battery)
      const node = c.node && c.node.split("/").pop() !== c.name ? c.node : "";
      const row = el("tr", {"data-component": c.name, "data-state": c.lifecycle_state,
                            "data-node": c.node || ""},
        node ? el("td", {}, c.name, el("span", {class: "node", text: " " + node}))
          : el("td", {text: c.name}),
        el("td", {class: "state"}, el("span", {class: "badge s-" + c.lifecycle_state,
          text: c.lifecycle_state})),
        el("td", {class: "health " + (c.health === "healthy" ? "h-healthy" : "h-bad"),
          text: c.health}),
        el("td", {class: "message", text: c.health_message || ""}),
        el("td", {class: "restarts", text: String(c.restarts)}),
        el("td", {class: "pid", text: c.pid ? String(c.pid) : "-"}),
        el("td", {class: "host", text: c.host}),
        el("td", {class: "phase", text: c.phase}),
        el("td", {}, ...["start", "stop", "restart"].map((v) => el("button", {
          class: "cmd", text: v, "data-cmd": v, "data-component": c.name,
          onclick: (e) => lifecycle(e.target, c.name, v)})),
          el("span", {class: "cmd-result", "data-cmd-result": c.name,
            text: S.results[name + " " + c.name] || ""})));
      body.append(row);
    }
    for (const b of document.querySelectorAll("button.cmd, button.act, button.set"))
      b.disabled = !S.allowed;
    colourGraph();
  }
  async function lifecycle(btn, comp, verb) {
    const key = S.current + " " + comp;
    S.results[key] = verb + " …"; renderComponents();
    const r = await api("POST", `/api/systems/${enc(S.current)}/components/${enc(comp)}/${verb}`);
    S.results[key] = r.ok ? `${verb} → ${r.result && r.result.state}` : `${verb}: ${r.error}`;
    renderComponents();
  }

  // --- config and actions ----------------------------------------------------------
  function renderDetails() {
    const box = $("#details"), info = S.info[S.current] || {};
    box.replaceChildren();
    for (const [name, c] of Object.entries(info.components || {})) {
      const part = el("div", {class: "comp", "data-component": name},
        el("h3", {text: `${name} `}, el("small", {class: "muted", text: c.type})));
      if (c.error) part.append(el("p", {class: "refusal", text: c.error}));
      for (const f of c.config) {
        const live = liveValue(S.current, name, f.name);
        const input = el("input", {value: fieldText(live ? live.value : f.value),
          "data-field": `${name}.${f.name}`, "data-source": live ? "live" : "file",
          title: f.description || f.type});
        const note = el("span", {class: "refusal", "data-refusal": `${name}.${f.name}`});
        const set = async () => {
          let value = input.value;
          try { value = JSON.parse(value); } catch (e) { /* a plain string */ }
          note.textContent = "…"; note.className = "result";
          const r = await api("PUT", `/api/systems/${enc(S.current)}/components/${enc(name)}`
            + `/config/${enc(f.name)}`, {value});
          note.className = r.ok ? "result ok" : "refusal";
          note.textContent = r.ok ? "set" : r.error;
        };
        input.addEventListener("keydown", (e) => { if (e.key === "Enter") set(); });
        part.append(el("div", {class: "field"}, el("label", {text: f.name}),
          el("span", {class: "muted", text: f.type}), input,
          el("button", {class: "set", text: "set", "data-set": `${name}.${f.name}`,
            onclick: set}), note));
      }
      for (const a of c.actions) {
        const inputs = a.params.map((p) => el("input", {placeholder: p.name +
          (p.required ? "" : ` = ${JSON.stringify(p.default)}`), "data-param": p.name,
          title: p.type || ""}));
        const out = el("span", {class: "result", "data-result": `${name}.${a.name}`});
        const run = async () => {
          const args = {};
          inputs.forEach((i) => {
            if (i.value === "") return;
            try { args[i.dataset.param] = JSON.parse(i.value); }
            catch (e) { args[i.dataset.param] = i.value; }
          });
          out.textContent = "…"; out.className = "result";
          const r = await api("POST", `/api/systems/${enc(S.current)}/components/${enc(name)}`
            + `/actions/${enc(a.name)}`, {args});
          out.className = r.ok ? "result ok" : "refusal";
          out.textContent = r.ok ? "→ " + short(r.result) : r.error;
        };
        part.append(el("div", {class: "action"}, el("button", {class: "act", text: a.name,
          "data-action": `${name}.${a.name}`, title: a.description, onclick: run}),
          ...inputs, out));
      }
      part.append(el("div", {class: "logs-head muted", text: "log"}),
        el("ol", {class: "logs", "data-logs": name}));
      box.append(part);
    }
    renderLogs();
    renderComponents();
  }

  // --- live parameters -------------------------------------------------------------
  const fieldText = (v) => typeof v === "string" ? v : JSON.stringify(v);
  function liveValue(system, comp, field) {
    const v = (S.params[system] || {})[comp];
    return v && v.values && field in v.values && !(v.errors || {})[field]
      ? {value: v.values[field]} : null;
  }
  function setParams(system, comp, view) {
    (S.params[system] = S.params[system] || {})[comp] = view;
    if (system !== S.current) return;
    for (const input of document.querySelectorAll("#details input[data-field]")) {
      const [c, ...rest] = input.dataset.field.split(".");
      const live = c === comp ? liveValue(system, comp, rest.join(".")) : null;
      if (!live) continue;
      input.dataset.source = "live";
      // never overwrite what someone is typing
      if (document.activeElement !== input) input.value = fieldText(live.value);
    }
  }

  // --- logs ------------------------------------------------------------------------
  function addLogs(system, lines) {
    const by = (S.logs[system] = S.logs[system] || {});
    for (const l of lines) {
      const kept = (by[l.component] = by[l.component] || []);
      kept.push(l);
      if (kept.length > S.logMax) kept.splice(0, kept.length - S.logMax);
    }
  }
  function logItem(l) {
    const t = new Date((l.time || 0) * 1000).toLocaleTimeString();
    return el("li", {class: "log l-" + l.level_name, "data-level": l.level_name},
      el("span", {class: "muted", text: t + " "}),
      el("span", {class: "level", text: l.level_name.toUpperCase() + " "}),
      el("span", {class: "logger muted", text: "[" + l.logger + "] "}),
      el("span", {class: "msg", text: l.msg}));
  }
  function renderLogs() {
    const by = S.logs[S.current] || {};
    for (const list of document.querySelectorAll("#details ol.logs")) {
      list.replaceChildren(...(by[list.dataset.logs] || []).map(logItem));
      list.scrollTop = list.scrollHeight;
    }
  }
  function appendLogs(system, lines) {
    addLogs(system, lines);
    if (system !== S.current) return;
    const lists = {};
    for (const list of document.querySelectorAll("#details ol.logs"))
      lists[list.dataset.logs] = list;
    for (const l of lines) {
      const list = lists[l.component];
      if (!list) continue;
      list.append(logItem(l));
      while (list.children.length > S.logMax) list.firstElementChild.remove();
      list.scrollTop = list.scrollHeight;
    }
  }

  // --- events ----------------------------------------------------------------------
  function firingItem(f) {
    const t = new Date((f.time || 0) * 1000).toLocaleTimeString();
    const acts = el("span", {class: "actions"});
    for (const a of f.actions || []) acts.append(el("span", {class: a.ok ? "ok" : "err",
      text: ` ${a.action}${a.ok ? " ✓" : " ✗ " + (a.message || "")}`}));
    return el("li", {class: "firing", "data-event": f.event},
      el("span", {class: "muted", text: t + " "}), el("span", {class: "ev", text: f.event}),
      acts, el("div", {class: "values", text: short(f.values || {})}));
  }
  function renderEvents() {
    const list = $("#events"), name = S.current;
    list.replaceChildren(...(S.firings[name] || []).slice().reverse().map(firingItem));
    $("#no-firing").hidden = list.children.length > 0;
    const trig = $("#triggers");
    trig.replaceChildren(el("span", {id: "trigger-result", class: "result"}));
    const first = Object.values(S.states[name] || {})[0];
    for (const ev of (first && first.events) || [])
      trig.append(el("button", {class: "cmd", text: "trigger " + ev, "data-trigger": ev,
        onclick: async () => {
          const r = await api("POST", `/api/systems/${enc(name)}/events/${enc(ev)}/trigger`);
          $("#trigger-result").textContent = r.ok ? `${ev} triggered` : `${ev}: ${r.error}`;
        }}));
    renderComponents();
  }
  function addFiring(system, f) {
    const list = (S.firings[system] = S.firings[system] || []);
    list.push(f);
    if (list.length > 200) list.shift();
    if (system === S.current) {
      $("#no-firing").hidden = true;
      $("#events").prepend(firingItem(f));
      const items = $("#events").children;
      while (items.length > 200) items[items.length - 1].remove();
    }
  }

  // --- topics ----------------------------------------------------------------------
  function plot(canvas, series) {
    const w = canvas.width = canvas.clientWidth || 200, h = canvas.height = 60;
    const ctx = canvas.getContext("2d");
    ctx.clearRect(0, 0, w, h);
    if (series.length < 2) return;
    const ys = series.map((p) => p[1]);
    const lo = Math.min(...ys), hi = Math.max(...ys), span = hi - lo || 1;
    const t0 = series[0][0], dt = series[series.length - 1][0] - t0 || 1;
    ctx.strokeStyle = "#3c7dd9"; ctx.lineWidth = 1.5; ctx.beginPath();
    series.forEach(([t, y], i) => {
      const x = (t - t0) / dt * (w - 2) + 1, yy = h - 3 - (y - lo) / span * (h - 6);
      if (i) ctx.lineTo(x, yy); else ctx.moveTo(x, yy);
    });
    ctx.stroke();
  }
  function topicCard(t) {
    const id = "topic-" + t.topic;
    let card = document.getElementById(id);
    if (!card) {
      card = el("div", {class: "topic", id, "data-topic": t.topic, "data-kind": t.kind},
        el("div", {class: "name", text: t.topic}),
        el("div", {class: "type", text: t.type}));
      if (t.kind === "number") card.append(el("canvas"));
      if (t.kind === "image") card.append(el("img", {alt: t.topic, "data-topic": t.topic,
        hidden: ""}));
      card.append(el("div", {class: "val"}));
      $("#topics").append(card);
    }
    const val = $(".val", card);
    if (t.error) val.textContent = t.error;
    else if (t.kind === "number") {
      val.textContent = t.value == null ? "no message yet" : String(Number(t.value.toPrecision
        ? t.value.toPrecision(6) : t.value));
      plot($("canvas", card), t.series || []);
    } else if (t.kind === "image") {
      val.textContent = t.image_seq ? "" : "no picture yet";
      const img = $("img", card);
      if (t.image_seq && img.dataset.seq !== String(t.image_seq) && img.dataset.loading !== "1") {
        img.dataset.loading = "1";
        const next = `/api/systems/${enc(t.system)}/topics/image?name=${enc(t.topic)}`
          + `&seq=${t.image_seq}`;
        img.onload = () => { img.dataset.loading = ""; img.hidden = false; };
        img.onerror = () => { img.dataset.loading = ""; };
        img.dataset.seq = String(t.image_seq);
        img.src = next;
      }
    } else val.textContent = t.value == null ? "no message yet" :
      (typeof t.value === "string" ? t.value : JSON.stringify(t.value, null, 1));
  }
  function renderTopics() {
    $("#topics").replaceChildren();
    for (const t of Object.values(S.topics)) if (t.system === S.current) topicCard(t);
  }

  // --- live ------------------------------------------------------------------------
  function onUpdate(u) {
    if (u.type === "hello") {
      S.states = {}; S.firings = {};
      if (u.log_lines) S.logMax = u.log_lines;
      for (const [n, hosts] of Object.entries(u.state)) S.states[n] = hosts;
      for (const [n, fs] of Object.entries(u.firings)) S.firings[n] = fs;
      renderSystems();
      if (S.current) { renderComponents(); renderEvents(); }
    } else if (u.type === "state") {
      const isNew = !(u.system in S.states);
      S.states[u.system] = u.hosts;
      if (isNew) renderSystems();
      if (u.system === S.current) renderComponents();
    } else if (u.type === "firing") {
      addFiring(u.system, u.firing);
    } else if (u.type === "params") {
      setParams(u.system, u.component, u);
    } else if (u.type === "logs") {
      appendLogs(u.system, u.lines);
    } else if (u.type === "topics") {
      for (const t of u.topics) {
        S.topics[t.system + " " + t.topic] = t;
        if (t.system === S.current) topicCard(t);
      }
    }
  }
  function connect() {
    const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://")
      + location.host + "/api/ws");
    ws.onopen = () => { $("#conn").className = "conn on"; $("#conn").textContent = "live"; };
    ws.onmessage = (m) => onUpdate(JSON.parse(m.data));
    ws.onclose = () => {
      $("#conn").className = "conn off"; $("#conn").textContent = "disconnected";
      setTimeout(connect, 1000);
    };
  }
  async function start() {
    const a = await api("GET", "/api/auth");
    S.allowed = !!(a && a.commands_allowed);
    $("#auth").textContent = S.allowed ? "" : "read-only (open the address with its #token=)";
    connect();
  }
  window.sugarDashboard = S;
  start();
})();
