//! [`Endpoint`]: where a role's services live (the name prefix and the
//! iceoryx2 domain), and the node a role opens them with.

use super::shm::{mend_stuck_services, start_shm_mender};
use super::{Ipc, IpcError, init_logging};
use iceoryx2::prelude::*;

/// Where a role's services live: the service-name prefix and the iceoryx2
/// domain (the file prefix of every iceoryx2 resource; `None` keeps
/// iceoryx2's own default, so C and C++ peers with a default configuration
/// see the same services).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// Prefix of every service name (`<prefix>/<suffix>`), so that systems can run side by side.
    pub service_prefix: String,
    /// The iceoryx2 domain; `None` for iceoryx2's default.
    pub domain: Option<String>,
}

impl Default for Endpoint {
    fn default() -> Self {
        Self {
            service_prefix: slipnav_interfaces::service::DEFAULT_PREFIX.to_string(),
            domain: None,
        }
    }
}

impl Endpoint {
    /// `<prefix>/<suffix>` as an iceoryx2 service name.
    pub fn service_name(&self, suffix: &str) -> Result<ServiceName, IpcError> {
        let name = format!("{}/{}", self.service_prefix, suffix);
        ServiceName::new(&name).map_err(|e| IpcError::new(format!("service name '{name}'"), e))
    }

    /// The iceoryx2 configuration of this endpoint.
    fn config(&self) -> Result<Config, IpcError> {
        let mut config = Config::default();
        if let Some(domain) = &self.domain {
            config.global.prefix = FileName::new(domain.as_bytes())
                .map_err(|e| IpcError::new(format!("domain '{domain}'"), e))?;
        }
        Ok(config)
    }

    /// A node for `role`. Creating a node removes the resources of dead
    /// nodes (a peer killed with SIGKILL leaves its files behind); the
    /// explicit call makes that independent of the configuration.
    pub fn node(&self, role: &str) -> Result<Node<Ipc>, IpcError> {
        init_logging();
        let config = self.config()?;
        let name = NodeName::new(role).map_err(|e| IpcError::new(format!("node name '{role}'"), e))?;
        // Before the node: creating it cleans up dead nodes, which is where
        // an unfinished file of a dead creator makes iceoryx2 wait for ever.
        start_shm_mender(&config);
        let node = NodeBuilder::new()
            .name(&name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
            .create::<Ipc>()
            .map_err(|e| IpcError::new(format!("node '{role}'"), e))?;
        let _ = node.try_cleanup_dead_nodes();
        mend_stuck_services(&config);
        Ok(node)
    }
}
