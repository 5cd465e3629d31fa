//! The `host` keys: host names and their validation into a [`Placement`].
//!
//! A host name is 1 to [`MAX_HOST_LEN`] characters of `a-z`, `0-9` and `-`, not
//! starting with `-` (it becomes part of the gateway agent id `gateway-<host>`).

use super::error::Diagnostics;
use super::placement::{DEFAULT_HOST, Placement};
use super::raw::RawScenario;
use toml::Spanned;

/// The longest host name.
pub const MAX_HOST_LEN: usize = 32;
/// Vehicle ids starting with this are reserved for the per-host gateway agents,
/// `gateway-<host>`, that will carry the edges crossing hosts.
pub const GATEWAY_PREFIX: &str = "gateway-";

// `gateway-<host>` is a valid vehicle id for every host name.
const _: () = assert!(GATEWAY_PREFIX.len() + MAX_HOST_LEN <= super::validate::MAX_ID_LEN);

/// Why a string is not a host name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HostNameError {
    #[error("it is empty")]
    Empty,
    #[error("it is longer than {MAX_HOST_LEN} characters")]
    TooLong,
    #[error("it contains {0:?}")]
    Character(char),
    #[error("it starts with '-'")]
    LeadingHyphen,
}

/// Whether `name` matches `[a-z0-9][a-z0-9-]*` and has at most [`MAX_HOST_LEN`] characters.
pub fn check_host_name(name: &str) -> Result<(), HostNameError> {
    let ok_char = |c: char| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-';
    if name.is_empty() {
        Err(HostNameError::Empty)
    } else if name.chars().count() > MAX_HOST_LEN {
        Err(HostNameError::TooLong)
    } else if let Some(c) = name.chars().find(|&c| !ok_char(c)) {
        Err(HostNameError::Character(c))
    } else if name.starts_with('-') {
        Err(HostNameError::LeadingHyphen)
    } else {
        Ok(())
    }
}

/// The placement the `host` keys of `raw` ask for ([`Placement::default`] when
/// there are none); a diagnostic at the value of every bad host name.
pub(crate) fn check_hosts(d: &mut Diagnostics, raw: &RawScenario) -> Option<Placement> {
    let reference = raw.reference.get_ref().host.as_ref();
    let vehicles: Vec<Option<&Spanned<String>>> = raw
        .vehicles
        .iter()
        .map(|v| v.get_ref().host.as_ref())
        .collect();
    let monitor = raw.monitor.as_ref().and_then(|m| m.get_ref().host.as_ref());
    if reference.is_none() && monitor.is_none() && vehicles.iter().all(Option::is_none) {
        return Some(Placement::default());
    }

    let mut ok = true;
    let mut check = |key: String, host: Option<&Spanned<String>>| {
        if let Some(h) = host {
            if let Err(why) = check_host_name(h.get_ref()) {
                d.at(
                    h.span(),
                    format!(
                        "{key} = {:?} is not a host name: {why}; a host name is 1 to {MAX_HOST_LEN} characters of a-z, 0-9 and '-', not starting with '-'",
                        h.get_ref()
                    ),
                );
                ok = false;
            }
        }
    };
    check("reference.host".into(), reference);
    for (k, (host, v)) in vehicles.iter().zip(&raw.vehicles).enumerate() {
        let id = v.get_ref().id.get_ref();
        let label = if id.is_empty() {
            format!("vehicle #{}", k + 1)
        } else {
            format!("vehicle {id:?}")
        };
        check(format!("{label}: host"), *host);
    }
    check("monitor.host".into(), monitor);
    if !ok {
        return None;
    }

    let mut hosts: Vec<String> = vec![reference.map_or(DEFAULT_HOST, |h| h.get_ref()).to_owned()];
    let mut index_of = |host: Option<&Spanned<String>>| match host {
        None => 0,
        Some(h) => match hosts.iter().position(|known| known == h.get_ref()) {
            Some(i) => i,
            None => {
                hosts.push(h.get_ref().clone());
                hosts.len() - 1
            }
        },
    };
    let vehicle_hosts: Vec<usize> = vehicles.iter().map(|&h| index_of(h)).collect();
    let monitor_host = index_of(monitor);
    Placement::explicit(hosts, vehicle_hosts, monitor_host)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn host_names_follow_the_pattern() {
        for good in [
            "a",
            "0",
            "alpha",
            "bravo-2",
            "a-",
            "9lives",
            &"x".repeat(32),
        ] {
            assert_eq!(check_host_name(good), Ok(()), "{good:?}");
        }
        for (bad, why) in [
            ("", HostNameError::Empty),
            ("Alpha", HostNameError::Character('A')),
            ("a_b", HostNameError::Character('_')),
            ("a.b", HostNameError::Character('.')),
            ("a b", HostNameError::Character(' ')),
            ("caf\u{e9}", HostNameError::Character('\u{e9}')),
            ("-a", HostNameError::LeadingHyphen),
            ("-", HostNameError::LeadingHyphen),
        ] {
            assert_eq!(check_host_name(bad), Err(why), "{bad:?}");
        }
        assert_eq!(
            check_host_name(&"x".repeat(33)),
            Err(HostNameError::TooLong)
        );
    }

    #[test]
    fn the_reasons_read_as_messages() {
        assert_eq!(
            HostNameError::TooLong.to_string(),
            "it is longer than 32 characters"
        );
        assert_eq!(HostNameError::Character('_').to_string(), "it contains '_'");
    }
}
