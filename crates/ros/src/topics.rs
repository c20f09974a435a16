//! The node's topics, their types and QoS: reliable, volatile, keep-last 10 for
//! commands, odometry, joint states and diagnostics; `/tf` reliable keep-last 100, as
//! tf2's broadcaster publishes it.

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{
    MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription,
};
use serde::Serialize;

use crate::msg::RosType;
use crate::msg::diagnostic::DiagnosticArray;
use crate::msg::geometry::{Twist, TwistStamped};
use crate::msg::nav::Odometry;
use crate::msg::sensor::JointState;
use crate::msg::std_msgs::Bool;
use crate::msg::tf::TfMessage;
use crate::params::NodeParams;

/// Why a topic was not created.
#[derive(Debug, thiserror::Error)]
#[error("{what}: {message}")]
pub struct TopicError {
    /// The node or topic.
    pub what: String,
    /// RustDDS's or ros2-client's message.
    pub message: String,
}

fn qos(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::DEFAULT,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// The command subscription: plain or stamped.
pub enum CmdVel {
    /// `geometry_msgs/msg/Twist`.
    Plain(Subscription<Twist>),
    /// `geometry_msgs/msg/TwistStamped`.
    Stamped(Subscription<TwistStamped>),
}

/// Every publisher and subscription of the node.
pub struct Topics {
    /// The node (kept alive with its entities).
    pub node: Node,
    /// `cmd_vel`.
    pub cmd_vel: CmdVel,
    /// `arm` (`std_msgs/msg/Bool`: true arms, false disarms).
    pub arm: Subscription<Bool>,
    /// `odom`.
    pub odom: Publisher<Odometry>,
    /// `/tf`.
    pub tf: Option<Publisher<TfMessage>>,
    /// `joint_states`.
    pub joint_states: Publisher<JointState>,
    /// `/diagnostics`.
    pub diagnostics: Publisher<DiagnosticArray>,
}

fn name(namespace: &str, base: &str) -> Result<Name, TopicError> {
    Name::new(namespace, base).map_err(|e| TopicError {
        what: format!("topic {namespace}/{base}"),
        message: format!("{e:?}"),
    })
}

fn topic<M: RosType>(
    node: &mut Node,
    name: &Name,
    qos: &QosProfile,
) -> Result<rustdds::Topic, TopicError> {
    node.create_topic(name, MessageTypeName::new(M::PACKAGE, M::NAME), qos)
        .map_err(|e| TopicError {
            what: format!("topic of {}", M::NAME),
            message: format!("{e:?}"),
        })
}

fn publisher<M: RosType + Serialize>(
    node: &mut Node,
    name: &Name,
    qos: &QosProfile,
) -> Result<Publisher<M>, TopicError> {
    let t = topic::<M>(node, name, qos)?;
    node.create_publisher(&t, Some(qos.clone()))
        .map_err(|e| TopicError {
            what: format!("publisher {}", M::NAME),
            message: format!("{e:?}"),
        })
}

fn subscription<M: RosType + 'static>(
    node: &mut Node,
    name: &Name,
    qos: &QosProfile,
) -> Result<Subscription<M>, TopicError> {
    let t = topic::<M>(node, name, qos)?;
    node.create_subscription(&t, Some(qos.clone()))
        .map_err(|e| TopicError {
            what: format!("subscription {}", M::NAME),
            message: format!("{e:?}"),
        })
}

impl Topics {
    /// The node `params.node_name` in `params.namespace` with its topics.
    ///
    /// # Errors
    /// [`TopicError`] naming the node or topic.
    pub fn create(context: &ros2_client::Context, params: &NodeParams) -> Result<Self, TopicError> {
        let ns = params.namespace.as_str();
        let node_name = NodeName::new(ns, &params.node_name).map_err(|e| TopicError {
            what: format!("node {ns}/{}", params.node_name),
            message: format!("{e:?}"),
        })?;
        let mut node = context
            .new_node(node_name, NodeOptions::new().enable_rosout(false))
            .map_err(|e| TopicError {
                what: format!("node {}", params.node_name),
                message: format!("{e:?}"),
            })?;
        let q10 = qos(10);
        let cmd_vel = name(ns, "cmd_vel")?;
        let cmd_vel = if params.use_stamped_vel {
            CmdVel::Stamped(subscription(&mut node, &cmd_vel, &q10)?)
        } else {
            CmdVel::Plain(subscription(&mut node, &cmd_vel, &q10)?)
        };
        let arm = subscription(&mut node, &name(ns, "arm")?, &q10)?;
        let odom = publisher(&mut node, &name(ns, "odom")?, &q10)?;
        let tf = if params.enable_odom_tf {
            Some(publisher(&mut node, &name("/", "tf")?, &qos(100))?)
        } else {
            None
        };
        let joint_states = publisher(&mut node, &name(ns, "joint_states")?, &q10)?;
        let diagnostics = publisher(&mut node, &name("/", "diagnostics")?, &q10)?;
        Ok(Self {
            node,
            cmd_vel,
            arm,
            odom,
            tf,
            joint_states,
            diagnostics,
        })
    }
}
