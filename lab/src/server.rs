//! `heli lab`'s web server: the page (embedded), server-sent events with the live state, the
//! commands, and the downloads, over [`crate::http`] (bounded requests, connections and
//! waits). One thread owns the simulation (FMU instances belong to one thread); requests
//! reach it through a queue, and each connection has a thread of its own.
use crate::http::{self, Request};
use crate::page;
use crate::sim::{Command, Event, Lab, Sample, Status};
use anyhow::anyhow;
use harness::results::LAB_RECORD_HEADER;
use std::collections::VecDeque;
use std::io::Write;
use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Where the server listens and what it runs.
pub struct Options {
    /// 127.0.0.1 unless the user asks for another address.
    pub host: String,
    /// Serve an address beyond loopback: every request must then carry the secret.
    pub expose: bool,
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
    server: http::Stop,
    jobs: mpsc::Sender<(Job, Reply)>,
    guard: Guard,
}

impl Stopper {
    /// The secret of this start (tests send it as the page does).
    pub fn secret(&self) -> &str {
        self.guard.secret()
    }

    /// Ends the simulation (waiting for it to clean up) and makes `serve` return.
    pub fn stop(&self) {
        let (reply, done) = mpsc::channel();
        if self.jobs.send((Job::Quit, reply)).is_ok() {
            let _ = done.recv_timeout(Duration::from_secs(10));
        }
        self.server.stop();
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

type Reply = mpsc::Sender<Result<Answer, String>>;

/// What the simulation thread answers: a command's JSON, or a download, which a recording
/// sends from its file on disk.
enum Answer {
    Text(String),
    File(std::fs::File),
}

/// Who may use the server: requests for this server's own names only (a page served under
/// another name, as DNS rebinding makes one, is refused), commands only from its own page
/// (their Origin) and with the secret of this start, which the page receives and a foreign
/// page cannot read. Served beyond loopback, every request needs the secret.
#[derive(Clone)]
pub struct Guard {
    /// The Host values of this server: `127.0.0.1:PORT`, `localhost:PORT`, `[::1]:PORT`.
    hosts: Vec<String>,
    secret: String,
    exposed: bool,
}

/// The header that carries the secret of a command.
pub const SECRET_HEADER: &str = "X-Heli-Secret";

impl Guard {
    fn new(port: u16, exposed: bool) -> anyhow::Result<Guard> {
        let mut bytes = [0u8; 16];
        getrandom::fill(&mut bytes)
            .map_err(|e| anyhow!("no random numbers for the secret: {e}"))?;
        Ok(Guard {
            hosts: ["127.0.0.1", "localhost", "[::1]"]
                .iter()
                .map(|h| format!("{h}:{port}"))
                .collect(),
            secret: bytes.iter().map(|b| format!("{b:02x}")).collect(),
            exposed,
        })
    }

    /// The secret of this start.
    pub fn secret(&self) -> &str {
        &self.secret
    }

    /// Why `request` may not be served, with its status, if it may not.
    fn refuse(&self, request: &Request, command: bool) -> Option<(u16, String)> {
        let header = |name: &'static str| request.header(name).map(str::to_string);
        let query_secret = request.query("secret").map(str::to_string);
        let secret_ok = |s: Option<String>| s.as_deref() == Some(self.secret.as_str());
        let host = header("Host").unwrap_or_default();
        if !self.exposed && !self.hosts.iter().any(|h| h.eq_ignore_ascii_case(&host)) {
            return Some((
                421,
                format!(
                    "this server answers to {} only, not to the host \"{host}\"",
                    self.hosts.join(", ")
                ),
            ));
        }
        if self.exposed && !secret_ok(query_secret.clone()) && !secret_ok(header(SECRET_HEADER)) {
            return Some((
                403,
                "this lab is served beyond loopback: give its secret".into(),
            ));
        }
        if command {
            let origin = header("Origin").unwrap_or_else(|| "(none)".into());
            let own = origin
                .strip_prefix("http://")
                .is_some_and(|o| o.eq_ignore_ascii_case(&host));
            if !own {
                return Some((
                    403,
                    format!("commands come from the lab's own page, not from origin {origin}"),
                ));
            }
            if !secret_ok(header(SECRET_HEADER)) {
                return Some((
                    403,
                    format!("a command needs the {SECRET_HEADER} of this start"),
                ));
            }
        }
        None
    }
}

/// Serves the lab until [`Stopper::stop`]; `ready` gets the URL once the server listens, and
/// the stopper.
pub fn serve(options: Options, ready: impl FnOnce(&str, Stopper)) -> anyhow::Result<()> {
    let loopback = matches!(
        options.host.as_str(),
        "127.0.0.1" | "localhost" | "::1" | "[::1]"
    );
    if !loopback && !options.expose {
        return Err(anyhow!(
            "--host {} serves the lab beyond this machine: anyone who reaches the address could \
             drive the simulation; pass --expose to do so (every request then needs the secret \
             printed with the URL)",
            options.host
        ));
    }
    let address = format!("{}:{}", options.host, options.port);
    let server = http::Server::bind(&address, http::Limits::default())
        .map_err(|e| anyhow!("cannot listen on {address}: {e}"))?;
    let port = server.port();
    let guard = Guard::new(port, options.expose)?;
    let url = if options.expose {
        format!("http://{}:{port}/?secret={}", options.host, guard.secret())
    } else {
        format!("http://127.0.0.1:{port}/")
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
            server: server.stopper(),
            jobs: jobs.clone(),
            guard: guard.clone(),
        },
    );
    server.serve(move |request| handle(request, jobs.clone(), published.clone(), &guard));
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
                    let _ = reply.send(Ok(Answer::Text(String::new())));
                    return;
                }
                Job::Command(c) => {
                    let start = c == Command::Start && !lab.running();
                    let r = lab
                        .apply(c, wall)
                        .map(|()| Answer::Text("{\"ok\":true}".to_string()));
                    if start && r.is_ok() {
                        let mut p = published.lock().unwrap_or_else(|e| e.into_inner());
                        p.samples.clear();
                        p.epoch += 1;
                    }
                    r
                }
                Job::Download(what) => {
                    let (file, empty) = match what {
                        "record" => (lab.record_file(), LAB_RECORD_HEADER),
                        "session_references.csv" => (lab.session_file(), "time,phi_ref,psi_ref\n"),
                        _ => (Ok(None), ""),
                    };
                    match (what, file) {
                        ("session.toml", _) => Ok(Answer::Text(lab.session_scenario())),
                        (_, Ok(Some(f))) => Ok(Answer::File(f)),
                        (_, Ok(None)) => Ok(Answer::Text(empty.to_string())),
                        (_, Err(e)) => Err(e),
                    }
                }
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

fn respond(request: Request, status: u16, content_type: &str, body: String) {
    request.respond(status, &[("Content-Type", content_type)], body.as_bytes());
}

fn error_json(message: &str) -> String {
    serde_json::json!({ "error": message }).to_string()
}

fn handle(
    request: Request,
    jobs: mpsc::Sender<(Job, Reply)>,
    p: Arc<Mutex<Published>>,
    guard: &Guard,
) {
    let method = request.method.clone();
    let url = request.path().to_string();
    let command = method == "POST";
    if let Some((status, why)) = guard.refuse(&request, command) {
        return respond(request, status, "application/json", error_json(&why));
    }
    let ask = |job: Job| -> Result<Answer, String> {
        let (reply, answer) = mpsc::channel();
        jobs.send((job, reply))
            .map_err(|_| "the simulation has stopped".to_string())?;
        answer
            .recv_timeout(Duration::from_secs(10))
            .map_err(|_| "the simulation did not answer".to_string())?
    };
    match (method.as_str(), url.as_str()) {
        ("GET", "/") => {
            let secret = guard.secret();
            let page = page::index(page::Transport::Server { secret });
            respond(request, 200, "text/html; charset=utf-8", page)
        }
        ("GET", name) if page::asset(&name[1..]).is_some() => {
            let (content_type, text) = page::asset(&name[1..]).expect("just found");
            respond(request, 200, content_type, text.into())
        }
        ("GET", "/events") => stream(request, p),
        ("GET", "/heli_record.csv") => match ask(Job::Download("record")) {
            Ok(csv) => download(request, "heli_record.csv", "text/csv", csv),
            Err(e) => respond(request, 503, "application/json", error_json(&e)),
        },
        ("GET", "/session_references.csv") => match ask(Job::Download("session_references.csv")) {
            Ok(csv) => download(request, "session_references.csv", "text/csv", csv),
            Err(e) => respond(request, 503, "application/json", error_json(&e)),
        },
        ("GET", "/session.toml") => match ask(Job::Download("session.toml")) {
            Ok(toml) => download(request, "session.toml", "application/toml", toml),
            Err(e) => respond(request, 503, "application/json", error_json(&e)),
        },
        ("POST", "/command") => {
            let parsed = serde_json::from_slice::<Command>(&request.body)
                .map_err(|e| format!("not a command: {e}"));
            // The simulation thread checks the command (Lab::apply) and answers why not.
            match parsed.and_then(|c| ask(Job::Command(c))) {
                Ok(Answer::Text(ok)) => respond(request, 200, "application/json", ok),
                Ok(Answer::File(_)) => respond(
                    request,
                    500,
                    "application/json",
                    error_json("the simulation answered the command with a file"),
                ),
                Err(e) => respond(request, 400, "application/json", error_json(&e)),
            }
        }
        (_, path) => {
            let message = format!("no page {path}");
            respond(request, 404, "application/json", error_json(&message))
        }
    }
}

fn download(request: Request, name: &str, content_type: &str, body: Answer) {
    let disposition = format!("attachment; filename=\"{name}\"");
    let headers = [
        ("Content-Type", content_type),
        ("Content-Disposition", disposition.as_str()),
    ];
    match body {
        Answer::Text(text) => request.respond(200, &headers, text.as_bytes()),
        // Streamed from the file: a long session never sits in memory.
        Answer::File(file) => request.respond_file(&headers, file),
    }
}

/// Server-sent events: every 50 ms the status and the samples the tab has not seen; the first
/// event has the whole history. Ends when the tab goes away.
fn stream(request: Request, p: Arc<Mutex<Published>>) {
    let head = [
        ("Content-Type", "text/event-stream"),
        ("Cache-Control", "no-cache"),
    ];
    let Some(mut w) = request.into_stream(&head) else {
        return;
    };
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
            let event = Event {
                status: p.status.as_ref(),
                samples,
                reset,
            };
            serde_json::to_string(&event).unwrap_or_default()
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
