//! `view.html` in a real browser: headless Chromium driven over the DevTools protocol
//! (`--remote-debugging-pipe`: NUL-terminated JSON messages on file descriptors 3 and 4).
//!
//! For a planar run and a 3-D run: the page loads from the file system with no exception, no console
//! error or warning and no error logged; screenshots at `t = 0` and at the end differ where the arm is
//! (the page reports where its bodies are drawn, `window.eludeProbe()`), and the obstacle is drawn
//! (its centre pixel is neither the background nor the arm, the same in both shots for a fixed
//! obstacle).
//!
//! The browser: `$ELUDE_CHROMIUM`, else `chromium`, `chromium-browser`, `google-chrome` on `PATH`.
//! Without one the test says so and passes, except when `CI` is set: then it fails.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

use base64::Engine;
use serde_json::{Value, json};

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 700;
/// The page background (`#f4f5f7`).
const BACKGROUND: [u8; 3] = [0xf4, 0xf5, 0xf7];

fn find_browser() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("ELUDE_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"] {
        for dir in std::env::split_paths(&path) {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    None
}

/// A DevTools session over the pipe.
struct Browser {
    child: Child,
    to: ChildStdin,
    from: Receiver<Value>,
    next_id: u64,
    session: Option<String>,
    /// Events received while waiting for replies.
    events: Vec<Value>,
    profile: PathBuf,
}

impl Browser {
    fn launch(exe: &Path, profile: PathBuf) -> Browser {
        std::fs::create_dir_all(&profile).unwrap();
        // fd 3: commands to the browser (our stdin pipe), fd 4: its replies (our stdout pipe).
        let script = r#"exec "$0" "$@" 3<&0 4>&1 0</dev/null 1>/dev/null"#;
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(script)
            .arg(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--remote-debugging-pipe",
                "--enable-unsafe-swiftshader",
                "--use-angle=swiftshader",
                "--disable-extensions",
                "--no-first-run",
                "--no-default-browser-check",
                "--hide-scrollbars",
                "--mute-audio",
                &format!("--user-data-dir={}", profile.display()),
                &format!("--window-size={WIDTH},{HEIGHT}"),
                "about:blank",
            ])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting the browser");
        let to = child.stdin.take().unwrap();
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut buf = vec![];
            while out.read_until(0, &mut buf).map(|n| n > 0).unwrap_or(false) {
                buf.pop_if(|b| *b == 0);
                if let Ok(v) = serde_json::from_slice::<Value>(&buf) {
                    if tx.send(v).is_err() {
                        break;
                    }
                }
                buf.clear();
            }
        });
        Browser { child, to, from: rx, next_id: 0, session: None, events: vec![], profile }
    }

    /// Sends a command (to the page session once attached) and waits for its reply.
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if let Some(s) = &self.session {
            msg["sessionId"] = json!(s);
        }
        let mut bytes = serde_json::to_vec(&msg).unwrap();
        bytes.push(0);
        self.to.write_all(&bytes).unwrap();
        self.to.flush().unwrap();
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let v = self.from.recv_timeout(left).unwrap_or_else(|_| panic!("no reply to {method}"));
            if v.get("id").and_then(Value::as_u64) == Some(id) {
                if let Some(e) = v.get("error") {
                    panic!("{method} failed: {e}");
                }
                return v["result"].clone();
            }
            self.events.push(v);
        }
    }

    /// Waits until `expression` evaluates to `true` in the page.
    fn wait_for(&mut self, expression: &str, what: &str) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while Instant::now() < deadline {
            let r = self.call("Runtime.evaluate", json!({ "expression": expression, "returnByValue": true }));
            if r["result"]["value"] == json!(true) {
                return;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        let dom = self.eval("document.body ? document.body.outerHTML.slice(0, 2000) : 'no body'");
        panic!("timed out waiting for {what}; page: {dom}");
    }

    fn eval(&mut self, expression: &str) -> Value {
        let r = self.call("Runtime.evaluate", json!({ "expression": expression, "returnByValue": true }));
        if let Some(e) = r.get("exceptionDetails") {
            panic!("evaluating {expression}: {e}");
        }
        r["result"]["value"].clone()
    }

    /// The page's problems so far: exceptions, console errors and warnings, logged errors.
    fn problems(&mut self) -> Vec<String> {
        while let Ok(v) = self.from.try_recv() {
            self.events.push(v);
        }
        let mut out = vec![];
        for e in &self.events {
            let p = &e["params"];
            match e["method"].as_str() {
                Some("Runtime.exceptionThrown") => out.push(format!("exception: {}", p["exceptionDetails"])),
                Some("Runtime.consoleAPICalled") => {
                    let kind = p["type"].as_str().unwrap_or("");
                    if matches!(kind, "error" | "warning" | "assert") {
                        out.push(format!("console.{kind}: {}", p["args"]));
                    }
                }
                Some("Log.entryAdded") => {
                    let entry = &p["entry"];
                    if entry["level"] == "error" {
                        out.push(format!("log error: {}", entry["text"]));
                    } else if entry["level"] == "warning" {
                        eprintln!("browser log warning (not the page's): {}", entry["text"]);
                    }
                }
                _ => {}
            }
        }
        out
    }

    fn screenshot(&mut self) -> Image {
        let r = self.call("Page.captureScreenshot", json!({ "format": "png" }));
        let bytes = base64::engine::general_purpose::STANDARD.decode(r["data"].as_str().unwrap()).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let channels = info.color_type.samples();
        Image { width: info.width as usize, height: info.height as usize, channels, data: buf }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

struct Image {
    width: usize,
    height: usize,
    channels: usize,
    data: Vec<u8>,
}

impl Image {
    fn pixel(&self, x: f64, y: f64) -> Option<[u8; 3]> {
        let (x, y) = (x.round(), y.round());
        if x < 0.0 || y < 0.0 || x as usize >= self.width || y as usize >= self.height {
            return None;
        }
        let i = (y as usize * self.width + x as usize) * self.channels;
        Some([self.data[i], self.data[i + 1], self.data[i + 2]])
    }
}

fn distance(a: [u8; 3], b: [u8; 3]) -> i32 {
    (0..3).map(|i| (a[i] as i32 - b[i] as i32).abs()).sum()
}

/// Where the page draws the arm's bodies and the obstacles.
struct Probe {
    bodies: Vec<[f64; 2]>,
    obstacles: Vec<[f64; 2]>,
}

fn probe(b: &mut Browser) -> Probe {
    let v = b.eval("JSON.stringify(window.eludeProbe())");
    let v: Value = serde_json::from_str(v.as_str().unwrap()).unwrap();
    let points = |key: &str| -> Vec<[f64; 2]> {
        v[key].as_array().unwrap().iter().map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]).collect()
    };
    Probe { bodies: points("bodies"), obstacles: points("obstacles") }
}

/// Opens `file` at `query` (`t=0`, `t=end`), waits for the page, and returns its screenshot and probe.
fn open(b: &mut Browser, file: &Path, query: &str) -> (Image, Probe) {
    let url = format!("file://{}?{query}", file.display());
    b.call("Page.navigate", json!({ "url": url }));
    b.wait_for(
        &format!(
            "document.readyState === 'complete' && location.search === '?{query}' && \
             document.body && (document.body.dataset.ready === '1' || !!document.body.dataset.error)"
        ),
        &format!("{} to load", url),
    );
    let error = b.eval("document.body.dataset.error || ''");
    assert_eq!(error, json!(""), "{url}: the page reports an error");
    // Two animation frames, so that the canvas holds the shown time.
    b.eval("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))");
    let shot = b.screenshot();
    let p = probe(b);
    (shot, p)
}

fn view_file(dir: &Path, scenario: &str, variant: &str) -> PathBuf {
    let sf = elude::runs::suite::builtin(scenario).unwrap();
    let out = elude::runs::suite::run(&sf.resolve(Some(variant)).unwrap()).unwrap();
    let path = dir.join(format!("{scenario}-{variant}.html"));
    std::fs::write(&path, out.view).unwrap();
    path
}

fn check_view(b: &mut Browser, file: &Path, fixed_obstacle: bool) {
    let (start, p0) = open(b, file, "t=0");
    let (end, p1) = open(b, file, "t=end");
    let problems = b.problems();
    assert!(problems.is_empty(), "{}: {problems:#?}", file.display());
    assert_eq!((start.width, start.height), (end.width, end.height));
    // The arm moved: where its bodies are drawn at t = 0 or at the end, the two shots differ.
    let moved = |p: &Probe| {
        p.bodies
            .iter()
            .filter(|q| match (start.pixel(q[0], q[1]), end.pixel(q[0], q[1])) {
                (Some(a), Some(c)) => distance(a, c) > 60,
                _ => false,
            })
            .count()
    };
    let (m0, m1) = (moved(&p0), moved(&p1));
    assert!(
        m0 * 2 >= p0.bodies.len() && m1 * 2 >= p1.bodies.len(),
        "{}: the shots differ at {m0} of {} arm points at t = 0 and {m1} of {} at the end",
        file.display(),
        p0.bodies.len(),
        p1.bodies.len()
    );
    // The arm is drawn: its points are not the background.
    for (shot, p) in [(&start, &p0), (&end, &p1)] {
        let drawn =
            p.bodies.iter().filter_map(|q| shot.pixel(q[0], q[1])).filter(|c| distance(*c, BACKGROUND) > 60);
        assert!(drawn.count() * 2 >= p.bodies.len(), "{}: arm not drawn", file.display());
    }
    // Far from the arm (at both times) and from the bottom bar, most of the picture is unchanged.
    let near = |x: f64, y: f64| p0.bodies.iter().chain(&p1.bodies).any(|q| (q[0] - x).hypot(q[1] - y) < 60.0);
    let (mut same, mut total) = (0, 0);
    for y in (0..start.height.saturating_sub(220)).step_by(7) {
        for x in (0..start.width.saturating_sub(360)).step_by(7) {
            let (xf, yf) = (x as f64, y as f64);
            if near(xf, yf) {
                continue;
            }
            total += 1;
            same += (distance(start.pixel(xf, yf).unwrap(), end.pixel(xf, yf).unwrap()) <= 30) as usize;
        }
    }
    assert!(same as f64 > 0.8 * total as f64, "{}: {same} of {total} far pixels unchanged", file.display());
    // The obstacle is drawn: around its centre (9 pixels, 4 px apart, off the grid lines through
    // round coordinates) the picture is far from the background (grid lines are within 70 of it).
    assert!(!p0.obstacles.is_empty());
    let around = |shot: &Image, q: &[f64; 2]| -> Vec<[u8; 3]> {
        let mut v = vec![];
        for dy in [-4.0, 0.0, 4.0] {
            for dx in [-4.0, 0.0, 4.0] {
                v.extend(shot.pixel(q[0] + dx + 2.0, q[1] + dy + 2.0));
            }
        }
        v
    };
    for (i, q) in p0.obstacles.iter().enumerate() {
        let c0 = around(&start, q);
        let covered = c0.iter().filter(|c| distance(**c, BACKGROUND) > 100).count();
        assert!(covered >= 7, "{}: obstacle {i} not drawn around {q:?}: {c0:?}", file.display());
        if fixed_obstacle {
            let c1 = around(&end, q);
            let same = c0.iter().zip(&c1).filter(|(a, b)| distance(**a, **b) <= 30).count();
            assert!(same >= 7, "{}: fixed obstacle {i} changed: {c0:?} → {c1:?}", file.display());
        }
    }
}

#[test]
fn view_html_in_headless_chromium() {
    let Some(exe) = find_browser() else {
        let message = "no Chromium found (set ELUDE_CHROMIUM, or install Debian's `chromium`): the view \
                       was not tested in a browser";
        if std::env::var_os("CI").is_some() {
            panic!("{message} (CI is set: this is a failure)");
        }
        eprintln!("skipped: {message}");
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view_browser");
    std::fs::create_dir_all(&dir).unwrap();
    let planar = view_file(&dir, "s61_euclid_limited", "avoid");
    let arm = view_file(&dir, "arm7_pose_sphere", "avoid");
    let mut b = Browser::launch(&exe, dir.join("profile"));
    let targets = b.call("Target.createTarget", json!({ "url": "about:blank" }));
    let attached =
        b.call("Target.attachToTarget", json!({ "targetId": targets["targetId"], "flatten": true }));
    b.session = attached["sessionId"].as_str().map(String::from);
    b.call("Runtime.enable", json!({}));
    b.call("Log.enable", json!({}));
    b.call("Page.enable", json!({}));
    b.call(
        "Emulation.setDeviceMetricsOverride",
        json!({ "width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": false }),
    );
    check_view(&mut b, &planar, true);
    // The sphere of arm7_pose_sphere moves: its centre is checked at t = 0 only.
    check_view(&mut b, &arm, false);
}
