//! `heli lab`'s web server: the page (embedded), server-sent events with the live state, the
//! commands, and the downloads. One thread owns the simulation (FMU instances belong to one
//! thread); requests reach it through a queue, and each browser tab has a thread of its own.
use crate::sim::{Command, Lab, Sample, Status};
use anyhow::anyhow;
use std::collections::VecDeque;
use std::io::{Read, Write};
use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Where the server listens and what it runs.
pub struct Options {
    /// 127.0.0.1 unless the user asks for another address.
    pub host: String,
    /// 0: any free port.
    pub port: u16,
    pub plant: PathBuf,
    pub controller: PathBuf,
}

/// A request to the simulation thread.
enum Job {
    Command(Command),
    Download(&'static str),
    /// End: the simulation thread drops the lab (its FMUs' extraction folders go with it).
    Quit,
}

/// Stops a running [`serve`] from another thread (a signal handler's thread, a test).
#[derive(Clone)]
pub struct Stopper {
    server: Arc<tiny_http::Server>,
    jobs: mpsc::Sender<(Job, Reply)>,
}

impl Stopper {
    /// Ends the simulation (waiting for it to clean up) and makes `serve` return.
    pub fn stop(&self) {
        let (reply, done) = mpsc::channel();
        if self.jobs.send((Job::Quit, reply)).is_ok() {
            let _ = done.recv_timeout(Duration::from_secs(10));
        }
        self.server.unblock();
    }
}

/// What the simulation thread publishes for the event streams.
#[derive(Default)]
struct Published {
    status: Option<Status>,
    samples: VecDeque<(u64, Sample)>,
    /// The sequence number of the newest sample.
    newest: Option<u64>,
    /// START clears the samples: the streams start over.
    epoch: u64,
    /// The simulation's sequence number of the newest sample copied here.
    copied: Option<u64>,
}

type Reply = mpsc::Sender<Result<String, String>>;

const PAGE: &str = include_str!("../page/index.html");
const SCRIPT: &str = include_str!("../page/app.js");
const STYLE: &str = include_str!("../page/style.css");
/// The largest command body read.
const MAX_BODY: usize = 16 * 1024;

/// Serves the lab until [`Stopper::stop`]; `ready` gets the URL once the server listens, and
/// the stopper.
pub fn serve(options: Options, ready: impl FnOnce(&str, Stopper)) -> anyhow::Result<()> {
    let address = format!("{}:{}", options.host, options.port);
    let server = Arc::new(
        tiny_http::Server::http(&address)
            .map_err(|e| anyhow!("cannot listen on {address}: {e}"))?,
    );
    let url = match server.server_addr() {
        tiny_http::ListenAddr::IP(a) => format!("http://{a}/"),
        #[allow(unreachable_patterns)]
        _ => format!("http://{address}/"),
    };
    let published = Arc::new(Mutex::new(Published::default()));
    let (jobs, inbox) = mpsc::channel::<(Job, Reply)>();
    // The simulation thread: it opens the FMUs itself (their instances stay on it).
    let (started, start_result) = mpsc::channel();
    {
        let published = published.clone();
        std::thread::Builder::new()
            .name("heli-lab-simulation".into())
            .spawn(move || simulate(options.plant, options.controller, inbox, published, started))
            .map_err(|e| anyhow!("cannot start the simulation thread: {e}"))?;
    }
    start_result
        .recv()
        .map_err(|_| anyhow!("the simulation thread ended"))??;
    ready(
        &url,
        Stopper {
            server: server.clone(),
            jobs: jobs.clone(),
        },
    );
    for request in server.incoming_requests() {
        let jobs = jobs.clone();
        let published = published.clone();
        std::thread::spawn(move || handle(request, jobs, published));
    }
    Ok(())
}

fn simulate(
    plant: PathBuf,
    controller: PathBuf,
    inbox: mpsc::Receiver<(Job, Reply)>,
    published: Arc<Mutex<Published>>,
    started: mpsc::Sender<anyhow::Result<()>>,
) {
    let mut lab = match Lab::new(&plant, &controller) {
        Ok(lab) => {
            let _ = started.send(Ok(()));
            lab
        }
        Err(e) => {
            let _ = started.send(Err(e));
            return;
        }
    };
    let clock = Instant::now();
    loop {
        let wall = clock.elapsed().as_secs_f64();
        while let Ok((job, reply)) = inbox.try_recv() {
            let answer = match job {
                Job::Quit => {
                    drop(lab);
                    let _ = reply.send(Ok(String::new()));
                    return;
                }
                Job::Command(c) => {
                    let start = c == Command::Start && !lab.running();
                    let r = lab.apply(c, wall).map(|()| "{\"ok\":true}".to_string());
                    if start && r.is_ok() {
                        let mut p = published.lock().unwrap_or_else(|e| e.into_inner());
                        p.samples.clear();
                        p.epoch += 1;
                    }
                    r
                }
                Job::Download(what) => Ok(match what {
                    "record" => lab.record_csv(),
                    "session.csv" => lab.session_csv(),
                    _ => lab.session_scenario(),
                }),
            };
            let _ = reply.send(answer);
        }
        let _ = lab.advance_to(wall, 0.1);
        {
            let mut p = published.lock().unwrap_or_else(|e| e.into_inner());
            let (new, newest) = lab.samples_after(p.copied);
            if !new.is_empty() {
                p.copied = Some(newest);
            }
            for s in new {
                let n = p.newest.map_or(0, |n| n + 1);
                p.samples.push_back((n, s));
                p.newest = Some(n);
            }
            let keep =
                (crate::sim::HISTORY / (crate::sim::H * crate::sim::SAMPLE_EVERY as f64)) as usize;
            while p.samples.len() > keep {
                p.samples.pop_front();
            }
            p.status = Some(lab.status());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn respond(request: tiny_http::Request, status: u16, content_type: &str, body: String) {
    let header = tiny_http::Header::from_bytes("Content-Type", content_type).expect("ASCII");
    let response = tiny_http::Response::from_string(body)
        .with_status_code(status)
        .with_header(header);
    let _ = request.respond(response);
}

fn error_json(message: &str) -> String {
    serde_json::json!({ "error": message }).to_string()
}

fn handle(
    mut request: tiny_http::Request,
    jobs: mpsc::Sender<(Job, Reply)>,
    p: Arc<Mutex<Published>>,
) {
    let method = request.method().clone();
    let url = request.url().split('?').next().unwrap_or("").to_string();
    let ask = |job: Job| -> Result<String, String> {
        let (reply, answer) = mpsc::channel();
        jobs.send((job, reply))
            .map_err(|_| "the simulation has stopped".to_string())?;
        answer
            .recv_timeout(Duration::from_secs(10))
            .map_err(|_| "the simulation did not answer".to_string())?
    };
    use tiny_http::Method::{Get, Post};
    match (method, url.as_str()) {
        (Get, "/") => respond(request, 200, "text/html; charset=utf-8", PAGE.into()),
        (Get, "/app.js") => respond(
            request,
            200,
            "text/javascript; charset=utf-8",
            SCRIPT.into(),
        ),
        (Get, "/style.css") => respond(request, 200, "text/css; charset=utf-8", STYLE.into()),
        (Get, "/events") => stream(request, p),
        (Get, "/heli_record.csv") => match ask(Job::Download("record")) {
            Ok(csv) => download(request, "heli_record.csv", "text/csv", csv),
            Err(e) => respond(request, 503, "application/json", error_json(&e)),
        },
        (Get, "/session.csv") => match ask(Job::Download("session.csv")) {
            Ok(csv) => download(request, "session.csv", "text/csv", csv),
            Err(e) => respond(request, 503, "application/json", error_json(&e)),
        },
        (Get, "/session.toml") => match ask(Job::Download("session.toml")) {
            Ok(toml) => download(request, "session.toml", "application/toml", toml),
            Err(e) => respond(request, 503, "application/json", error_json(&e)),
        },
        (Post, "/command") => {
            let mut body = Vec::new();
            let read = request
                .as_reader()
                .take(MAX_BODY as u64 + 1)
                .read_to_end(&mut body);
            let parsed = match read {
                Err(e) => Err(format!("cannot read the request: {e}")),
                Ok(_) if body.len() > MAX_BODY => {
                    Err(format!("the command is longer than {MAX_BODY} bytes"))
                }
                Ok(_) => serde_json::from_slice::<Command>(&body)
                    .map_err(|e| format!("not a command: {e}")),
            };
            // The simulation thread checks the command (Lab::apply) and answers why not.
            match parsed.and_then(|c| ask(Job::Command(c))) {
                Ok(ok) => respond(request, 200, "application/json", ok),
                Err(e) => respond(request, 400, "application/json", error_json(&e)),
            }
        }
        (_, path) => {
            let message = format!("no page {path}");
            respond(request, 404, "application/json", error_json(&message))
        }
    }
}

fn download(request: tiny_http::Request, name: &str, content_type: &str, body: String) {
    let disposition = format!("attachment; filename=\"{name}\"");
    let response = tiny_http::Response::from_string(body)
        .with_header(tiny_http::Header::from_bytes("Content-Type", content_type).expect("ASCII"))
        .with_header(
            tiny_http::Header::from_bytes("Content-Disposition", disposition.as_bytes())
                .expect("ASCII"),
        );
    let _ = request.respond(response);
}

/// Server-sent events: every 50 ms the status and the samples the tab has not seen; the first
/// event has the whole history. Ends when the tab goes away.
fn stream(request: tiny_http::Request, p: Arc<Mutex<Published>>) {
    let mut w = request.into_writer();
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\n\
                Connection: keep-alive\r\n\r\n";
    if w.write_all(head.as_bytes())
        .and_then(|()| w.flush())
        .is_err()
    {
        return;
    }
    let (mut seen, mut epoch): (Option<u64>, u64) = (None, u64::MAX);
    loop {
        let event = {
            let p = p.lock().unwrap_or_else(|e| e.into_inner());
            if p.epoch != epoch {
                epoch = p.epoch;
                seen = None;
            }
            let samples: Vec<&Sample> = p
                .samples
                .iter()
                .filter(|(n, _)| seen.is_none_or(|s| *n > s))
                .map(|(_, s)| s)
                .collect();
            let reset = seen.is_none();
            seen = p.newest.or(seen);
            serde_json::json!({ "status": p.status, "samples": samples, "reset": reset })
        };
        let text = format!("data: {event}\n\n");
        if w.write_all(text.as_bytes())
            .and_then(|()| w.flush())
            .is_err()
        {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}
