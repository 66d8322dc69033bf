//! ARCHITECTURE.md's crate table against the manifests: every crate of the workspace and of the
//! separate test workspace `fmi-interop` has a row, and its "depends on" column is exactly the
//! crate's normal and build dependencies as `cargo metadata` reports them. And the build and the
//! test build resolve every shared dependency with the same features (`feature-union`), so the
//! test command compiles each crate once.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

fn workspace_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

/// The workspaces whose crates the table lists: the main one and the rust-fmi test workspace.
const WORKSPACES: [&str; 2] = [".", "fmi-interop"];

/// crate -> sorted dependency list ("name" or "name (build)").
fn from_metadata() -> BTreeMap<String, Vec<String>> {
    let mut crates = BTreeMap::new();
    for workspace in WORKSPACES {
        crates.extend(workspace_metadata(&workspace_root().join(workspace)));
    }
    crates
}

fn workspace_metadata(dir: &Path) -> BTreeMap<String, Vec<String>> {
    let output = Command::new(env!("CARGO"))
        .current_dir(dir)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let mut crates = BTreeMap::new();
    for package in metadata["packages"].as_array().unwrap() {
        let mut deps: Vec<String> = package["dependencies"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|d| match d["kind"].as_str() {
                None => Some(d["name"].as_str().unwrap().to_string()),
                Some("build") => Some(format!("{} (build)", d["name"].as_str().unwrap())),
                _ => None,
            })
            .collect();
        deps.sort();
        deps.dedup();
        crates.insert(package["name"].as_str().unwrap().to_string(), deps);
    }
    crates
}

/// The rows of the table under "## Crates".
fn from_architecture() -> BTreeMap<String, Vec<String>> {
    let text = std::fs::read_to_string(workspace_root().join("ARCHITECTURE.md")).unwrap();
    let section = text
        .split("\n## Crates\n")
        .nth(1)
        .expect("a Crates section")
        .split("\n## ")
        .next()
        .unwrap();
    let mut crates = BTreeMap::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        assert_eq!(cells.len(), 3, "three cells: {line}");
        let name = cells[0].trim_matches('`').to_string();
        let mut deps: Vec<String> = cells[2]
            .split(", ")
            .filter(|d| !d.is_empty() && *d != "—")
            .map(str::to_string)
            .collect();
        deps.sort();
        assert!(
            crates.insert(name.clone(), deps).is_none(),
            "{name} listed twice"
        );
    }
    crates
}

#[test]
fn the_crate_table_matches_the_manifests() {
    let manifests = from_metadata();
    let table = from_architecture();
    let members: Vec<&String> = manifests.keys().collect();
    let rows: Vec<&String> = table.keys().collect();
    assert_eq!(rows, members, "one row per workspace member");
    for (name, deps) in &manifests {
        assert_eq!(&table[name], deps, "dependencies of `{name}`");
    }
}

/// `package version -> features` of every dependency, resolved for the workspace's normal and
/// build dependencies, or with the dev-dependencies too (what `cargo test` builds).
fn resolved_features(with_dev: bool) -> BTreeMap<String, Vec<String>> {
    let edges = if with_dev {
        "normal,build,dev"
    } else {
        "normal,build"
    };
    let output = Command::new(env!("CARGO"))
        .current_dir(workspace_root())
        .args([
            "tree",
            "--workspace",
            "--offline",
            "--prefix",
            "none",
            "-e",
            edges,
            "-f",
            "{p}|{f}",
        ])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let mut features: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let Some((package, list)) = line.trim_end_matches(" (*)").split_once('|') else {
            continue;
        };
        let entry = features.entry(package.to_string()).or_default();
        entry.push(list.to_string());
        entry.sort();
        entry.dedup();
    }
    features
}

#[test]
fn build_and_test_build_resolve_shared_dependencies_alike() {
    let build = resolved_features(false);
    let test = resolved_features(true);
    assert!(
        build.len() > 50,
        "cargo tree listed {} packages",
        build.len()
    );
    let differing: Vec<String> = build
        .iter()
        .filter(|(package, features)| test.get(*package) != Some(*features))
        .map(|(package, features)| {
            format!(
                "{package}: build {features:?}, test build {:?}",
                test.get(package)
            )
        })
        .collect();
    assert!(
        differing.is_empty(),
        "the test build turns on other features of these dependencies, so `cargo test` would \
         recompile them and everything above them; add the test build's features in \
         feature-union/Cargo.toml:\n{}",
        differing.join("\n")
    );
}
