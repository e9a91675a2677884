//! The lab's HTTP layer from raw sockets, as a hostile client would use it: every limit holds
//! before anything is allocated for the request, idle and surplus connections are closed, and
//! the server goes on serving.

use heli_lab::http::{Limits, Server};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

const LIMITS: Limits = Limits {
    head: 1024,
    body: 64,
    read_timeout: Duration::from_millis(300),
    connections: 4,
};

/// A server answering "PATH BODY-LENGTH"; its address.
fn server() -> String {
    let s = Server::bind("127.0.0.1:0", LIMITS).unwrap();
    let address = format!("127.0.0.1:{}", s.port());
    std::thread::spawn(move || {
        s.serve(|r| {
            let text = format!("{} {}", r.path(), r.body.len());
            r.respond(200, &[("Content-Type", "text/plain")], text.as_bytes())
        })
    });
    address
}

/// Sends `bytes` and reads the answer to its end (the server closes every connection).
fn exchange(address: &str, bytes: &[u8]) -> String {
    let mut s = TcpStream::connect(address).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let _ = s.write_all(bytes);
    let mut out = String::new();
    let _ = s.read_to_string(&mut out);
    out
}

fn status(answer: &str) -> &str {
    answer.split(' ').nth(1).unwrap_or("")
}

#[test]
fn a_request_within_the_limits_is_served_with_its_body() {
    let a = server();
    let answer = exchange(
        &a,
        b"POST /command HTTP/1.1\r\nHost: h\r\nContent-Length: 5\r\n\r\nhello",
    );
    assert!(answer.starts_with("HTTP/1.1 200 OK\r\n"), "{answer}");
    assert!(answer.ends_with("/command 5"), "{answer}");
}

#[test]
fn a_huge_content_length_is_refused_before_any_of_it_is_read() {
    let a = server();
    let answer = exchange(
        &a,
        b"GET / HTTP/1.1\r\nHost: h\r\nContent-Length: 999999999999\r\n\r\n",
    );
    assert_eq!(status(&answer), "413", "{answer}");
    assert!(
        answer.contains("a body of 999999999999 bytes; at most 64 are taken"),
        "{answer}"
    );
    let answer = exchange(&a, b"POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n");
    assert_eq!(status(&answer), "501", "{answer}");
    // The server is still there.
    assert_eq!(status(&exchange(&a, b"GET / HTTP/1.1\r\n\r\n")), "200");
}

#[test]
fn a_long_header_line_or_too_many_headers_are_refused() {
    let a = server();
    let mut long = b"GET / HTTP/1.1\r\nX-Long: ".to_vec();
    long.extend(std::iter::repeat_n(b'a', 100_000));
    long.extend_from_slice(b"\r\n\r\n");
    let answer = exchange(&a, &long);
    assert_eq!(status(&answer), "431", "{answer}");
    let mut many = String::from("GET / HTTP/1.1\r\n");
    for i in 0..70 {
        many.push_str(&format!("X-{i}: 1\r\n"));
    }
    many.push_str("\r\n");
    let answer = exchange(&a, many.as_bytes());
    assert_eq!(status(&answer), "431", "{answer}");
    let answer = exchange(&a, b"NOT HTTP AT ALL\r\n\r\n");
    assert_eq!(status(&answer), "400", "{answer}");
}

#[test]
fn an_idle_connection_is_closed_after_the_read_timeout() {
    let a = server();
    let started = Instant::now();
    let mut s = TcpStream::connect(&a).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let mut out = String::new();
    let _ = s.read_to_string(&mut out);
    assert_eq!(status(&out), "408", "{out}");
    assert!(started.elapsed() < Duration::from_secs(5));
    // A request that stops halfway, too.
    let answer = exchange(&a, b"GET / HTTP/1.1\r\nHost");
    assert_eq!(status(&answer), "408", "{answer}");
}

#[test]
fn connections_beyond_the_limit_are_told_503_and_the_server_goes_on() {
    let a = server();
    // Four connections that send nothing hold the four places until their timeout.
    let idle: Vec<TcpStream> = (0..4).map(|_| TcpStream::connect(&a).unwrap()).collect();
    std::thread::sleep(Duration::from_millis(100));
    let answer = exchange(&a, b"GET / HTTP/1.1\r\n\r\n");
    assert_eq!(status(&answer), "503", "{answer}");
    assert!(answer.contains("4 connections are open"), "{answer}");
    drop(idle);
    std::thread::sleep(Duration::from_millis(600));
    assert_eq!(status(&exchange(&a, b"GET / HTTP/1.1\r\n\r\n")), "200");
}
