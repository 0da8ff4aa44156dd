//! Mending what dead creators leave behind: services left "in creation"
//! and unfinished shared-memory files of iceoryx2 0.10, which every later
//! open would wait on for ever.

use super::Ipc;
use iceoryx2::prelude::*;
use std::time::Duration;

/// Services of the domain left "in creation" by a creator that died, now
/// removed so that they can be created again; returns how many.
///
/// iceoryx2 0.10 marks a service in creation by the permissions of its
/// static config file (`services/<prefix><hash>.service`, owner read-write
/// until the creator finishes, read-only after) and never removes one whose
/// creator died: its dead-node cleanup skips a service it cannot read, and
/// every later open fails with `HangsInCreation` (fixed upstream after 0.10,
/// iceoryx2 issue 1584). A creator makes its service tag
/// (`nodes/<node id>/<prefix><hash>.service_tag`) before the config file,
/// so a file in creation that no live node holds a tag for has a dead
/// creator. Such a file is removed under a lock file of the domain, so that
/// two processes mending at once cannot remove a fresh file the other's
/// creator just made (a new creator cannot make one while the dead one's
/// file exists). This reads iceoryx2's file layout of 0.10
/// (`tests/faults.rs` kills roles in their creation window to check it).
pub fn mend_stuck_services(config: &Config) -> usize {
    use iceoryx2::node::NodeView as _;
    use std::os::unix::fs::PermissionsExt as _;
    let path_of = |bytes: &[u8]| std::path::PathBuf::from(String::from_utf8_lossy(bytes).into_owned());
    let prefix = String::from_utf8_lossy(config.global.prefix.as_bytes()).into_owned();
    let services = path_of(config.global.service_dir().as_bytes());
    let nodes = path_of(config.global.node_dir().as_bytes());
    let in_creation = |entry: &std::fs::DirEntry| {
        let name = entry.file_name().to_string_lossy().into_owned();
        let hash = name.strip_prefix(&prefix)?.strip_suffix(".service")?.to_string();
        let mode = entry.metadata().ok()?.permissions().mode() & 0o777;
        (mode == 0o600).then_some(hash)
    };
    let Ok(entries) = std::fs::read_dir(&services) else {
        return 0;
    };
    let stuck: Vec<String> = entries.flatten().filter_map(|e| in_creation(&e)).collect();
    if stuck.is_empty() {
        return 0;
    }
    let Ok(lock) = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(services.join(format!("{prefix}slipnav-mend.lock")))
    else {
        return 0;
    };
    if rustix::fs::flock(&lock, rustix::fs::FlockOperation::LockExclusive).is_err() {
        return 0;
    }
    let mut alive = Vec::new();
    let listed = Node::<Ipc>::list(config, |state| {
        if let NodeState::Alive(view) = state {
            alive.push(view.id().value());
        }
        CallbackProgression::Continue
    });
    if listed.is_err() {
        return 0;
    }
    let mut removed = 0;
    for hash in stuck {
        let tag = format!("{prefix}{hash}.service_tag");
        let held = alive
            .iter()
            .any(|id| nodes.join(id.to_string()).join(&tag).exists());
        let file = services.join(format!("{prefix}{hash}.service"));
        let still = std::fs::metadata(&file).is_ok_and(|m| m.permissions().mode() & 0o777 == 0o600);
        if !held && still && std::fs::remove_file(&file).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Where iceoryx2 0.10 keeps the shared memory of a domain on Linux.
const SHM_DIR: &str = "/dev/shm";

/// How long a shared-memory file may stay empty and unreadable before it is
/// taken for the unfinished file of a dead creator.
pub const UNFINISHED_SHM_AGE: Duration = Duration::from_secs(2);

/// Shared-memory files of the domain with prefix `prefix` left unfinished
/// by a creator that died, now removed; returns how many.
///
/// iceoryx2 0.10 creates a shared memory (`shm_open`, owner write only),
/// then gives it its size, then makes it readable. A process killed
/// between the first two steps leaves an empty file, and every later open
/// of it (a publisher connecting, the dead-node cleanup of a node creation
/// or of a service open) waits for ever: the open loop of
/// `iceoryx2-cal`'s `posix_shared_memory` retries an empty mapping without
/// checking its timeout. The soak (`bench/soak.sh`) found the map producer,
/// the simulated rover and then the launcher waiting there after kills in
/// the creation window. A live creator sizes its file within microseconds
/// of making it, so an empty, unreadable file older than `older_than` has a
/// dead creator (or one stopped between two system calls for that long); a
/// waiting open sees it gone and goes on.
pub fn mend_unfinished_shm(prefix: &str, older_than: Duration) -> usize {
    use std::os::unix::fs::PermissionsExt as _;
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return 0;
    };
    let now = std::time::SystemTime::now();
    let mut removed = 0;
    for entry in entries.flatten() {
        if !entry.file_name().to_string_lossy().starts_with(prefix) {
            continue;
        }
        let Ok(meta) = entry.metadata() else { continue };
        let unfinished = meta.is_file() && meta.len() == 0 && meta.permissions().mode() & 0o444 == 0;
        let old = meta
            .modified()
            .ok()
            .and_then(|made| now.duration_since(made).ok())
            .is_some_and(|age| age >= older_than);
        if unfinished && old && std::fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Runs [`mend_unfinished_shm`] on `config`'s domain twice a second for the
/// rest of the process, in a thread of its own (started once per domain),
/// so that an open that waits on an unfinished file, in any thread of the
/// process or in a peer, goes on within seconds.
pub(super) fn start_shm_mender(config: &Config) {
    static MENDED: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let prefix = String::from_utf8_lossy(config.global.prefix.as_bytes()).into_owned();
    let Ok(mut mended) = MENDED.lock() else { return };
    if mended.contains(&prefix) {
        return;
    }
    let watched = prefix.clone();
    let started = std::thread::Builder::new()
        .name("slipnav-shm-mender".to_string())
        .spawn(move || {
            loop {
                let removed = mend_unfinished_shm(&watched, UNFINISHED_SHM_AGE);
                if removed > 0 {
                    eprintln!(
                        "slipnav: removed {removed} empty shared-memory file(s) of domain {watched} \
                         left by a dead creator"
                    );
                }
                std::thread::sleep(Duration::from_millis(500));
            }
        });
    if started.is_ok() {
        mended.push(prefix);
    }
}
