//! The DDS participant as ROS 2's environment asks for it: `ROS_DOMAIN_ID`, and
//! `ROS_LOCALHOST_ONLY=1` or `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` for same-host
//! discovery over the loopback interface: RustDDS announces itself to the well-known
//! SPDP ports on 127.0.0.1, advertises loopback locators only and sends multicast, if at
//! all, only on the loopback interface; peers that send no multicast are found too.

use std::net::{IpAddr, Ipv4Addr};

use ros2_client::Context;
use rustdds::DomainParticipantBuilder;

/// Why the participant did not start.
#[derive(Debug, thiserror::Error)]
pub enum DdsError {
    /// A `ROS_DOMAIN_ID` that is not 0 ..= 232.
    #[error("ROS_DOMAIN_ID={0}: expected a number in 0 ..= 232")]
    DomainId(String),
    /// RustDDS.
    #[error("DDS: {0}")]
    Create(String),
}

/// Where peers are looked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Range {
    /// This host only, over the loopback interface.
    Localhost,
    /// Every interface (DDS's default).
    Subnet,
}

/// The domain and the range from the environment variables' values.
///
/// # Errors
/// [`DdsError::DomainId`] for a domain that is not a number in 0 ..= 232.
pub fn from_env(
    domain: Option<&str>,
    localhost_only: Option<&str>,
    discovery_range: Option<&str>,
) -> Result<(u16, Range), DdsError> {
    let domain = match domain.map(str::trim) {
        None | Some("") => 0,
        Some(d) => d
            .parse::<u16>()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| DdsError::DomainId(d.to_owned()))?,
    };
    let local = localhost_only.map(str::trim) == Some("1")
        || discovery_range.is_some_and(|r| r.trim().eq_ignore_ascii_case("LOCALHOST"));
    Ok((
        domain,
        if local {
            Range::Localhost
        } else {
            Range::Subnet
        },
    ))
}

/// A ROS 2 context on `domain` within `range`.
///
/// # Errors
/// [`DdsError::Create`] if RustDDS cannot open its sockets.
pub fn context(domain: u16, range: Range) -> Result<Context, DdsError> {
    let mut builder = DomainParticipantBuilder::new(domain);
    if range == Range::Localhost {
        builder = builder.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    let participant = builder
        .build()
        .map_err(|e| DdsError::Create(format!("{e:?}")))?;
    Context::from_domain_participant(participant).map_err(|e| DdsError::Create(format!("{e:?}")))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_ros_switches_select_the_range_and_a_bad_domain_is_named() {
        assert_eq!(from_env(None, None, None).unwrap(), (0, Range::Subnet));
        assert_eq!(
            from_env(Some("7"), Some("1"), None).unwrap(),
            (7, Range::Localhost)
        );
        assert_eq!(
            from_env(None, Some("0"), Some("LOCALHOST")).unwrap(),
            (0, Range::Localhost)
        );
        assert_eq!(
            from_env(None, None, Some("SUBNET")).unwrap().1,
            Range::Subnet
        );
        let e = from_env(Some("300"), None, None).unwrap_err().to_string();
        assert!(e.contains("ROS_DOMAIN_ID=300"), "{e}");
    }
}
