//! `formation certs`: a CA and one certificate per host for mutually authenticated
//! multi-host runs (`launch --host NAME --tls DIR`). Copy `ca.pem` and the host's
//! own `<host>.pem` and `<host>.key` to each host; keep `ca.key` off the hosts (it
//! only makes certificates).

use crate::exit::Exit;
use crate::tls::TlsError;
use crate::tls::make::{CertRequest, make};
use clap::Args;
use std::net::IpAddr;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct CertsArgs {
    /// The hosts, as the scenario names them: alpha,bravo.
    #[arg(long, value_delimiter = ',', required = true)]
    pub hosts: Vec<String>,
    /// An address a host is reached at, beyond loopback: HOST=IP (repeatable), e.g.
    /// alpha=10.0.0.1 (the other hosts check it when they connect).
    #[arg(long, value_name = "HOST=IP", value_parser = host_ip)]
    pub ip: Vec<(String, IpAddr)>,
    /// The folder to write into (created; none of its files may exist yet).
    #[arg(long)]
    pub out: PathBuf,
    /// How long the certificates are valid, in days (1 ..= 3650).
    #[arg(long, default_value_t = 365)]
    pub days: u32,
}

fn host_ip(text: &str) -> Result<(String, IpAddr), String> {
    let (host, ip) = text
        .split_once('=')
        .ok_or_else(|| format!("{text:?}: expected HOST=IP, e.g. alpha=10.0.0.1"))?;
    let ip = ip
        .parse()
        .map_err(|e| format!("{text:?}: {ip:?} is not an IP address: {e}"))?;
    Ok((host.to_string(), ip))
}

pub fn run(args: &CertsArgs) -> anyhow::Result<Exit> {
    let request = CertRequest {
        hosts: args.hosts.clone(),
        ips: args.ip.clone(),
        days: args.days,
    };
    let written: Vec<PathBuf> =
        make(&args.out, &request).map_err(anyhow::Error::new::<TlsError>)?;
    for path in &written {
        println!("{}", path.display());
    }
    println!(
        "certificates for {} in {} (valid {} days): give each host ca.pem, <host>.pem and \
         <host>.key, and `formation launch ... --host <host> --tls <folder>`; keep ca.key \
         elsewhere",
        args.hosts.join(", "),
        args.out.display(),
        args.days
    );
    Ok(Exit::Passed)
}
