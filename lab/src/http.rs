//! The lab's HTTP/1.1, bounded everywhere: a request's line and headers are read into a buffer
//! of [`Limits::head`] bytes (parsed by `httparse`, at most [`MAX_HEADERS`] headers), a body
//! only up to [`Limits::body`] bytes and only as its Content-Length says, everything within
//! [`Limits::read_timeout`]; at most [`Limits::connections`] connections at once (one more is
//! told 503 and closed); an accept that fails (no file descriptors left) is waited out, not the
//! end of the server. Every response closes its connection.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// The most headers a request may have.
pub const MAX_HEADERS: usize = 64;

/// What the server takes from a client.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// The request line and headers \[bytes\].
    pub head: usize,
    /// A body \[bytes\].
    pub body: usize,
    /// The longest wait for a request's bytes, and for a client to take a response's.
    pub read_timeout: Duration,
    /// Connections served at once (event streams included).
    pub connections: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            head: 16 * 1024,
            body: 16 * 1024,
            read_timeout: Duration::from_secs(10),
            connections: 64,
        }
    }
}

/// A request read whole, with the connection to answer on.
pub struct Request {
    pub method: String,
    /// The path and the query, as the request line has them.
    pub target: String,
    headers: Vec<(String, String)>,
    pub body: Vec<u8>,
    stream: TcpStream,
}

impl Request {
    /// The value of header `name` (any case), if the request has it.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }

    /// The path, without the query.
    pub fn path(&self) -> &str {
        self.target.split('?').next().unwrap_or("")
    }

    /// The value of `key` in the query, if there is one.
    pub fn query(&self, key: &str) -> Option<&str> {
        let (_, q) = self.target.split_once('?')?;
        q.split('&')
            .find_map(|kv| kv.strip_prefix(key).and_then(|r| r.strip_prefix('=')))
    }

    /// Answers with `body`.
    pub fn respond(self, status: u16, headers: &[(&str, &str)], body: &[u8]) {
        let mut s = self.stream;
        let _ = write_head(&mut s, status, headers, Some(body.len() as u64))
            .and_then(|()| s.write_all(body))
            .and_then(|()| s.flush());
    }

    /// Answers with the contents of `file`, streamed.
    pub fn respond_file(self, headers: &[(&str, &str)], mut file: std::fs::File) {
        let mut s = self.stream;
        let len = file.metadata().map(|m| m.len()).ok();
        let _ = write_head(&mut s, 200, headers, len)
            .and_then(|()| std::io::copy(&mut file, &mut s).map(|_| ()))
            .and_then(|()| s.flush());
    }

    /// Answers with a head of `headers` and no length, and hands over the connection for a
    /// stream that ends when the connection does.
    pub fn into_stream(self, headers: &[(&str, &str)]) -> Option<TcpStream> {
        let mut s = self.stream;
        write_head(&mut s, 200, headers, None).ok()?;
        s.flush().ok()?;
        Some(s)
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        408 => "Request Timeout",
        411 => "Length Required",
        413 => "Content Too Large",
        421 => "Misdirected Request",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        501 => "Not Implemented",
        503 => "Service Unavailable",
        _ => "",
    }
}

/// Answers a request that is not served with `status` and `{"error": why}`.
fn refuse(mut s: TcpStream, status: u16, why: &str) {
    let body = serde_json::json!({ "error": why }).to_string();
    let _ = write_head(
        &mut s,
        status,
        &[("Content-Type", "application/json")],
        Some(body.len() as u64),
    )
    .and_then(|()| s.write_all(body.as_bytes()));
}

fn write_head(
    s: &mut TcpStream,
    status: u16,
    headers: &[(&str, &str)],
    len: Option<u64>,
) -> std::io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {status} {}\r\nConnection: close\r\n",
        reason(status)
    );
    for (n, v) in headers {
        head.push_str(&format!("{n}: {v}\r\n"));
    }
    if let Some(len) = len {
        head.push_str(&format!("Content-Length: {len}\r\n"));
    }
    head.push_str("\r\n");
    s.write_all(head.as_bytes())
}

/// Why a request was not read: the status to answer and the reason (None: nothing to answer,
/// the client went away).
type Refused = Option<(u16, String)>;

/// Reads one request from `s` within `limits`.
fn read_request(mut s: TcpStream, limits: &Limits) -> Result<Request, (TcpStream, Refused)> {
    let mut buf = vec![0u8; limits.head];
    let mut filled = 0;
    let head_end = loop {
        if let Some(i) = find_end(&buf[..filled]) {
            break i;
        }
        if filled == buf.len() {
            let why = format!("the request line and headers exceed {} bytes", limits.head);
            return Err((s, Some((431, why))));
        }
        match s.read(&mut buf[filled..]) {
            Ok(0) => return Err((s, None)),
            Ok(n) => filled += n,
            Err(e) if timed_out(&e) => {
                let why = format!("no request within {:?}", limits.read_timeout);
                return Err((s, Some((408, why))));
            }
            Err(_) => return Err((s, None)),
        }
    };
    let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
    let mut parsed = httparse::Request::new(&mut headers);
    let bad = |why: String| Some((400, why));
    match parsed.parse(&buf[..head_end]) {
        Ok(httparse::Status::Complete(_)) => {}
        Ok(httparse::Status::Partial) => return Err((s, bad("an incomplete request".into()))),
        Err(httparse::Error::TooManyHeaders) => {
            let why = format!("more than {MAX_HEADERS} headers");
            return Err((s, Some((431, why))));
        }
        Err(e) => return Err((s, bad(format!("not an HTTP request: {e}")))),
    }
    let method = parsed.method.unwrap_or("").to_string();
    let target = parsed.path.unwrap_or("").to_string();
    let headers: Vec<(String, String)> = parsed
        .headers
        .iter()
        .map(|h| {
            (
                h.name.to_string(),
                String::from_utf8_lossy(h.value).into_owned(),
            )
        })
        .collect();
    let value = |name: &str| {
        headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.trim().to_string())
    };
    if value("Transfer-Encoding").is_some() {
        let why = "a body by Transfer-Encoding; send Content-Length".to_string();
        return Err((s, Some((501, why))));
    }
    let length = match value("Content-Length") {
        None => 0,
        Some(v) => match v.parse::<u64>() {
            Ok(n) if n <= limits.body as u64 => n as usize,
            Ok(n) => {
                let why = format!("a body of {n} bytes; at most {} are taken", limits.body);
                return Err((s, Some((413, why))));
            }
            Err(_) => return Err((s, bad(format!("Content-Length \"{v}\"")))),
        },
    };
    let mut body = buf[head_end..filled].to_vec();
    body.truncate(length);
    if body.len() < length {
        let mut rest = vec![0u8; length - body.len()];
        if let Err(e) = s.read_exact(&mut rest) {
            let why = if timed_out(&e) {
                Some((
                    408,
                    format!("the body did not come within {:?}", limits.read_timeout),
                ))
            } else {
                None
            };
            return Err((s, why));
        }
        body.extend_from_slice(&rest);
    }
    Ok(Request {
        method,
        target,
        headers,
        body,
        stream: s,
    })
}

fn timed_out(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
    )
}

/// The end of the head (after its blank line) in `buf`, if it is there.
fn find_end(buf: &[u8]) -> Option<usize> {
    buf.windows(4).position(|w| w == b"\r\n\r\n").map(|i| i + 4)
}

/// Ends [`Server::serve`]: its next accept returns and the loop ends.
#[derive(Clone)]
pub struct Stop {
    flag: Arc<AtomicBool>,
    address: std::net::SocketAddr,
}

impl Stop {
    pub fn stop(&self) {
        self.flag.store(true, Ordering::SeqCst);
        // Wakes the accept.
        let _ = TcpStream::connect_timeout(&self.address, Duration::from_secs(1));
    }
}

/// A listening socket and its limits.
pub struct Server {
    listener: TcpListener,
    limits: Limits,
    stop: Stop,
}

impl Server {
    pub fn bind(address: &str, limits: Limits) -> std::io::Result<Server> {
        let listener = TcpListener::bind(address)?;
        let local = listener.local_addr()?;
        // A wildcard address is woken through loopback.
        let wake = if local.ip().is_unspecified() {
            let ip: std::net::IpAddr = if local.is_ipv4() {
                std::net::Ipv4Addr::LOCALHOST.into()
            } else {
                std::net::Ipv6Addr::LOCALHOST.into()
            };
            std::net::SocketAddr::new(ip, local.port())
        } else {
            local
        };
        Ok(Server {
            listener,
            limits,
            stop: Stop {
                flag: Arc::new(AtomicBool::new(false)),
                address: wake,
            },
        })
    }

    pub fn port(&self) -> u16 {
        self.listener.local_addr().map_or(0, |a| a.port())
    }

    pub fn stopper(&self) -> Stop {
        self.stop.clone()
    }

    /// Serves each request on a thread of its own with `handle`, until stopped.
    pub fn serve(self, handle: impl Fn(Request) + Send + Sync + 'static) {
        let handle = Arc::new(handle);
        let active = Arc::new(AtomicUsize::new(0));
        let limits = self.limits;
        for conn in self.listener.incoming() {
            if self.stop.flag.load(Ordering::SeqCst) {
                return;
            }
            let s = match conn {
                Ok(s) => s,
                // Out of file descriptors (EMFILE), a connection reset before it was taken:
                // wait a moment and go on.
                Err(_) => {
                    std::thread::sleep(Duration::from_millis(50));
                    continue;
                }
            };
            let _ = s.set_read_timeout(Some(limits.read_timeout));
            let _ = s.set_write_timeout(Some(limits.read_timeout));
            if active.load(Ordering::SeqCst) >= limits.connections {
                let why = format!(
                    "{} connections are open, the most this lab serves",
                    limits.connections
                );
                refuse(s, 503, &why);
                continue;
            }
            active.fetch_add(1, Ordering::SeqCst);
            let (handle, counted) = (handle.clone(), active.clone());
            let spawned = std::thread::Builder::new()
                .name("heli-lab-http".into())
                .spawn(move || {
                    let _count = Count(counted);
                    match read_request(s, &limits) {
                        Ok(request) => handle(request),
                        Err((s, Some((status, why)))) => refuse(s, status, &why),
                        Err((_, None)) => {}
                    }
                });
            if spawned.is_err() {
                // No thread for it: the connection is dropped, the count given back.
                active.fetch_sub(1, Ordering::SeqCst);
            }
        }
    }
}

/// Gives a connection's place back when its thread ends, however it ends.
struct Count(Arc<AtomicUsize>);

impl Drop for Count {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}
