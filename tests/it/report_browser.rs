//! The demo study's `report.html` in a real browser: headless Chromium
//! driven over its DevTools protocol (`--remote-debugging-pipe`: JSON
//! messages on file descriptors 3 and 4, no WebSocket, no driver binary).
//! Checks: the page loads with no console error or exception; the 3D view
//! draws (a screenshot of the canvas is not blank) and changes when the
//! slider is clicked at another frame; the click moves the time cursor on
//! the charts; a frame link (peak table) selects that frame; the tables
//! sort on a header click.
//!
//! Chromium is looked up as `$SINEW_CHROMIUM`, `chromium`,
//! `chromium-browser`, `google-chrome`. Without one the test passes with a
//! note, unless `SINEW_REQUIRE_BROWSER=1` (CI), where it fails. With
//! `SINEW_SCREENSHOT_DIR` set, the screenshots are kept there.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

use base64::Engine;
use serde_json::{Value, json};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SINEW_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// A DevTools-protocol session with one page.
struct Browser {
    child: Child,
    stdin: ChildStdin,
    rx: Receiver<Value>,
    next_id: u64,
    session: String,
    /// Console errors, exceptions and error log entries seen so far.
    errors: Vec<String>,
    /// Events not yet consumed (method names).
    events: Vec<String>,
    profile: PathBuf,
}

const TIMEOUT: Duration = Duration::from_secs(60);

impl Browser {
    fn launch(exe: &Path) -> Browser {
        let profile = std::env::temp_dir().join(format!("sinew-chromium-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&profile);
        std::fs::create_dir_all(&profile).unwrap();
        // The shell moves our pipes to fds 3 (commands in) and 4 (replies out).
        let mut child = Command::new("sh")
            .arg("-c")
            .arg("exec \"$0\" \"$@\" 3<&0 4>&1 0</dev/null 1>/dev/null")
            .arg(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--enable-unsafe-swiftshader",
                "--allow-file-access-from-files",
                "--remote-debugging-pipe",
                "--window-size=1400,1000",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromium");
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let mut buf = Vec::new();
                match r.read_until(0, &mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(_) => {
                        buf.pop_if(|b| *b == 0);
                        if let Ok(v) = serde_json::from_slice::<Value>(&buf)
                            && tx.send(v).is_err()
                        {
                            break;
                        }
                    }
                }
            }
        });
        let mut b = Browser { child, stdin, rx, next_id: 0, session: String::new(), errors: Vec::new(), events: Vec::new(), profile };
        let target = b.call("Target.createTarget", json!({ "url": "about:blank" }));
        let id = target["targetId"].as_str().unwrap().to_string();
        let att = b.call("Target.attachToTarget", json!({ "targetId": id, "flatten": true }));
        b.session = att["sessionId"].as_str().unwrap().to_string();
        for m in ["Runtime.enable", "Log.enable", "Page.enable"] {
            b.call(m, json!({}));
        }
        b.call("Emulation.setDeviceMetricsOverride", json!({ "width": 1400, "height": 1000, "deviceScaleFactor": 1, "mobile": false }));
        b
    }

    fn note_event(&mut self, v: &Value) {
        let method = v["method"].as_str().unwrap_or("");
        let p = &v["params"];
        match method {
            "Runtime.consoleAPICalled" if matches!(p["type"].as_str(), Some("error" | "assert")) => {
                self.errors.push(format!("console.{}: {}", p["type"], p["args"]))
            }
            "Runtime.exceptionThrown" => self.errors.push(format!("exception: {}", p["exceptionDetails"])),
            "Log.entryAdded" if p["entry"]["level"] == "error" => self.errors.push(format!("log: {}", p["entry"])),
            _ => {}
        }
        self.events.push(method.to_string());
    }

    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if !self.session.is_empty() && !method.starts_with("Target.") {
            msg["sessionId"] = json!(self.session);
        }
        let mut bytes = serde_json::to_vec(&msg).unwrap();
        bytes.push(0);
        self.stdin.write_all(&bytes).and_then(|_| self.stdin.flush()).expect("write to chromium");
        let deadline = Instant::now() + TIMEOUT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(v) if v["id"] == json!(id) => {
                    assert!(v.get("error").is_none(), "{method}: {}", v["error"]);
                    return v["result"].clone();
                }
                Ok(v) => self.note_event(&v),
                Err(RecvTimeoutError::Timeout) => panic!("{method}: no reply from chromium within {TIMEOUT:?}"),
                Err(RecvTimeoutError::Disconnected) => panic!("{method}: chromium closed its pipe"),
            }
        }
    }

    fn wait_event(&mut self, method: &str) {
        let deadline = Instant::now() + TIMEOUT;
        loop {
            if let Some(i) = self.events.iter().position(|e| e == method) {
                self.events.drain(..=i);
                return;
            }
            match self.rx.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
                Ok(v) => self.note_event(&v),
                Err(_) => panic!("no {method} event within {TIMEOUT:?}"),
            }
        }
    }

    /// Evaluate `expr` in the page (promises awaited) and return its value.
    fn eval(&mut self, expr: &str) -> Value {
        let r = self.call("Runtime.evaluate", json!({ "expression": expr, "returnByValue": true, "awaitPromise": true }));
        assert!(r.get("exceptionDetails").is_none(), "{expr}: {}", r["exceptionDetails"]);
        r["result"]["value"].clone()
    }

    /// Two animation frames: whatever was requested has been drawn.
    fn settle(&mut self) {
        self.eval("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))");
    }

    fn click(&mut self, x: f64, y: f64) {
        for t in ["mousePressed", "mouseReleased"] {
            self.call("Input.dispatchMouseEvent", json!({ "type": t, "x": x, "y": y, "button": "left", "clickCount": 1 }));
        }
        self.settle();
    }

    /// Scroll `selector` into view and return its box (x, y, w, h) in the
    /// viewport (for clicks).
    fn rect(&mut self, selector: &str) -> (f64, f64, f64, f64) {
        let v = self.eval(&format!("(() => {{ const e = document.querySelector({:?}); e.scrollIntoView({{block: 'center'}}); const r = e.getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; }})()", selector));
        let f = |k: usize| v[k].as_f64().unwrap();
        (f(0), f(1), f(2), f(3))
    }

    /// The box of `selector` in the page (for screenshots).
    fn page_rect(&mut self, selector: &str) -> (f64, f64, f64, f64) {
        let (x, y, w, h) = self.rect(selector);
        let s = self.eval("[window.scrollX, window.scrollY]");
        (x + s[0].as_f64().unwrap(), y + s[1].as_f64().unwrap(), w, h)
    }

    fn screenshot(&mut self, (x, y, w, h): (f64, f64, f64, f64)) -> (Vec<u8>, Vec<u8>, usize, usize) {
        let r = self.call(
            "Page.captureScreenshot",
            json!({ "format": "png", "clip": { "x": x, "y": y, "width": w, "height": h, "scale": 1 }, "captureBeyondViewport": true }),
        );
        let png_bytes = base64::engine::general_purpose::STANDARD.decode(r["data"].as_str().unwrap()).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(&png_bytes));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        let rgb: Vec<u8> = match info.color_type {
            png::ColorType::Rgba => buf.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect(),
            png::ColorType::Rgb => buf,
            c => panic!("unexpected screenshot colour type {c:?}"),
        };
        (png_bytes, rgb, info.width as usize, info.height as usize)
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = writeln!(std::io::stderr(), "closing chromium");
        self.next_id += 1;
        let mut msg = serde_json::to_vec(&json!({ "id": self.next_id, "method": "Browser.close", "params": {} })).unwrap();
        msg.push(0);
        let _ = self.stdin.write_all(&msg);
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// The demo study run into a scratch folder; returns its report.
fn run_demo() -> PathBuf {
    let out = std::env::temp_dir().join(format!("sinew-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let text = std::fs::read_to_string(root().join("studies/demo.toml")).unwrap();
    let text = text
        .replace("output_dir = \"../outputs\"", &format!("output_dir = {:?}", out.display().to_string()))
        .replace("\"../", &format!("\"{}/", root().display()));
    let study = out.join("demo.toml");
    std::fs::write(&study, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("run").arg(&study).env("CI", "1").output().unwrap();
    assert!(o.status.success(), "sinew run: {}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    out.join("demo/report.html")
}

fn differing_pixels(a: &[u8], b: &[u8]) -> usize {
    a.chunks(3).zip(b.chunks(3)).filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 8)).count()
}

#[test]
fn demo_report_works_in_a_real_browser() {
    let Some(exe) = find_chromium() else {
        assert!(
            std::env::var("SINEW_REQUIRE_BROWSER").as_deref() != Ok("1"),
            "SINEW_REQUIRE_BROWSER=1 but no chromium found (set SINEW_CHROMIUM or install Debian's chromium package)"
        );
        eprintln!("note: no chromium found; the browser test did not run (set SINEW_REQUIRE_BROWSER=1 to make this a failure)");
        return;
    };
    let report = run_demo();
    let size = std::fs::metadata(&report).unwrap().len();
    eprintln!("report.html: {size} bytes");
    let shots = std::env::var_os("SINEW_SCREENSHOT_DIR").map(PathBuf::from);
    let keep = |name: &str, png: &[u8]| {
        if let Some(d) = &shots {
            std::fs::create_dir_all(d).unwrap();
            std::fs::write(d.join(name), png).unwrap();
        }
    };
    let mut b = Browser::launch(&exe);
    b.call("Page.navigate", json!({ "url": format!("file://{}", report.display()) }));
    b.wait_event("Page.loadEventFired");
    assert_eq!(b.eval("window.sinew && window.sinew.ready"), json!(true), "viewer script did not start");
    assert_eq!(b.eval("window.sinew.webgl"), json!(true), "no WebGL context");
    assert_eq!(b.eval("window.sinew.scene()"), json!("walk__unloaded"));
    let n = b.eval("window.sinew.nFrames()").as_u64().unwrap();
    assert!(n > 100, "{n} frames");
    b.settle();

    // The view draws: the canvas is far from uniform.
    let canvas = b.page_rect("#sw-canvas");
    let (png0, rgb0, w, h) = b.screenshot(canvas);
    keep("view_first_frame.png", &png0);
    let bg = [rgb0[0], rgb0[1], rgb0[2]];
    let drawn = rgb0.chunks(3).filter(|p| p.iter().zip(bg).any(|(x, y)| x.abs_diff(y) > 24)).count();
    assert!(drawn > w * h / 100, "canvas nearly blank: {drawn} of {} pixels differ from the background", w * h);

    // A real click at 3/4 of the slider: another frame, another picture,
    // and the time cursor moves right on every chart.
    let cursor = "Array.from(document.querySelectorAll('.sw-cursor')).map(c => +c.getAttribute('x1'))";
    let before = b.eval(cursor);
    let frame_text = b.eval("document.getElementById('sw-frame').textContent");
    let (sx, sy, sw, sh) = b.rect("#sw-slider");
    b.click(sx + 0.75 * sw, sy + sh / 2.0);
    let f = b.eval("window.sinew.frame()").as_u64().unwrap();
    assert!(f > n / 2 && f < n, "slider click at 3/4 gave frame {f} of {n}");
    assert_ne!(b.eval("document.getElementById('sw-frame').textContent"), frame_text);
    let after = b.eval(cursor);
    let (before, after) = (before.as_array().unwrap(), after.as_array().unwrap());
    assert!(!before.is_empty(), "no charts beside the view");
    for (x0, x1) in before.iter().zip(after) {
        assert!(x1.as_f64().unwrap() > x0.as_f64().unwrap() + 50.0, "time cursor did not move right: {x0} -> {x1}");
    }
    let canvas = b.page_rect("#sw-canvas");
    let (png1, rgb1, _, _) = b.screenshot(canvas);
    keep("view_later_frame.png", &png1);
    let diff = differing_pixels(&rgb0, &rgb1);
    assert!(diff > w * h / 200, "view unchanged between frames 0 and {f}: {diff} pixels differ");

    // A frame link: the first row of the peak-moment table, after sorting
    // by the time column; the view jumps to that job and time.
    let (x, y, _, _) = b.rect("#peak-moments thead th:nth-child(4)");
    b.click(x + 5.0, y + 5.0);
    let col = "Array.from(document.querySelectorAll('#peak-moments tbody tr')).map(r => +r.cells[3].getAttribute('data-v'))";
    let asc: Vec<f64> = serde_json::from_value(b.eval(col)).unwrap();
    assert!(asc.len() > 10 && asc.windows(2).all(|w| w[0] <= w[1]), "not ascending after one click: {asc:?}");
    b.click(x + 5.0, y + 5.0);
    let desc: Vec<f64> = serde_json::from_value(b.eval(col)).unwrap();
    assert!(desc.windows(2).all(|w| w[0] >= w[1]) && desc[0] > desc[desc.len() - 1], "not descending after two clicks: {desc:?}");
    let target = b
        .eval("(() => { const r = document.querySelector('#peak-moments tbody tr'); return [r.cells[0].textContent, +r.cells[5].getAttribute('data-v')]; })()");
    let (x, y, w2, h2) = b.rect("#peak-moments tbody tr td:nth-child(6) a");
    b.click(x + w2 / 2.0, y + h2 / 2.0);
    assert_eq!(b.eval("window.sinew.scene()"), target[0], "link did not select the job");
    let t_frame = b.eval("window.sinew.frameTime()").as_f64().unwrap();
    assert!((t_frame - target[1].as_f64().unwrap()).abs() < 0.02, "link went to t = {t_frame}, wanted {}", target[1]);

    // The page, for the record: the view with its charts, and the first
    // gait-cycle figure; no horizontal overflow.
    let width = b.eval("document.documentElement.scrollWidth").as_f64().unwrap();
    assert!(width <= 1400.0, "page wider than the window: {width} px");
    let view = b.page_rect("#view");
    let (png_view, _, _, _) = b.screenshot(view);
    keep("report_view.png", &png_view);
    let fig = b.page_rect(".fig");
    let (png_fig, _, _, _) = b.screenshot(fig);
    keep("report_figure.png", &png_fig);
    b.settle();
    let errors = std::mem::take(&mut b.errors);
    assert!(errors.is_empty(), "console errors: {errors:#?}");
    drop(b);
    let _ = std::fs::remove_dir_all(report.parent().and_then(Path::parent).unwrap());
}

/// A model with a mesh file in `Geometry/` beside it: the report draws that
/// body from the mesh (scaled by the model's `scale_factors`), the others
/// from their joint frames, and says how many meshes were missing.
#[test]
fn report_draws_meshes_found_beside_the_model() {
    let dir = std::env::temp_dir().join(format!("sinew-mesh-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("Geometry")).unwrap();
    std::fs::copy(root().join("models/gait10dof18musc_subject01.osim"), dir.join("gait.osim")).unwrap();
    // opensim-models' talus mesh (crates/sinew-io/tests/data/SOURCES.md).
    let talus = root().join("crates/sinew-io/tests/data/mesh/talus.vtp");
    std::fs::copy(&talus, dir.join("Geometry/talus.vtp")).unwrap();
    let r = |p: &str| root().join(p).display().to_string();
    let study = format!(
        "name = \"m\"\noutput_dir = \"out\"\n[defaults]\nstages = [\"ik\"]\n[models.gait]\nfile = \"gait.osim\"\nik_tasks = \"{}\"\n[[trials]]\nname = \"walk\"\nmodel = \"gait\"\nmarkers = \"{}\"\ntime = [0.5, 0.6]\n",
        r("motions/subject01_walk_Setup_IK.xml"),
        r("motions/subject01_walk.trc")
    );
    std::fs::write(dir.join("m.toml"), study).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("run").arg(dir.join("m.toml")).env("CI", "1").output().unwrap();
    assert!(o.status.success(), "{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(dir.join("out/m/report.html")).unwrap();
    let start = html.find("id=\"sw-data\">").unwrap() + "id=\"sw-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    let scenes: Value = serde_json::from_str(&html[start..end].replace("<\\/", "</")).unwrap();
    let bodies = scenes[0]["bodies"].as_array().unwrap();
    let talus_r = bodies.iter().find(|b| b["name"] == "talus_r").unwrap();
    let shapes = talus_r["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), 1);
    assert_eq!(shapes[0]["k"], "mesh");
    let p = base64::engine::general_purpose::STANDARD.decode(shapes[0]["p"].as_str().unwrap()).unwrap();
    let p: Vec<f32> = p.chunks(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let mesh = sinew_io::mesh::read(&talus).unwrap();
    assert_eq!(p.len(), 3 * mesh.positions.len());
    for (a, b) in p.chunks(3).zip(&mesh.positions) {
        for k in 0..3 {
            assert!((a[k] as f64 - 1.11398 * b[k] as f64).abs() < 1e-7, "vertex scaled by the model's 1.11398");
        }
    }
    let femur = bodies.iter().find(|b| b["name"] == "femur_r").unwrap();
    assert!(femur["shapes"].as_array().unwrap().iter().any(|s| s["k"] == "cyl"), "bodies without a mesh keep the skeleton");
    let notes = scenes[0]["notes"].to_string();
    assert!(notes.contains("18 of 19 mesh files not found"), "{notes}");
    let _ = std::fs::remove_dir_all(&dir);
}
