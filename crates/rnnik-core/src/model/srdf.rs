//! Self-collision exclusions from an SRDF: its `<disable_collisions link1= link2= reason=/>`.

use std::path::Path;

use super::bodies::{ExcludedPair, ExclusionReason};
use super::urdf::Tree;
use crate::error::ModelError;

/// Adds to `excluded` the pairs the SRDF file `path` disables, as pairs of chain links (a link
/// folded into a chain link counts as it); pairs within one chain link, pairs already excluded
/// and pairs with a link outside the placed tree add nothing.
///
/// # Errors
/// [`ModelError::MalformedSrdf`] when the file cannot be read, is not XML with a `<robot>` root,
/// or a `<disable_collisions>` lacks `link1` or `link2`; [`ModelError::UnknownSrdfLink`] when it
/// names a link the URDF does not have.
pub(crate) fn exclude(
    path: &Path,
    urdf: &urdf_rs::Robot,
    tree: &Tree,
    excluded: &mut Vec<ExcludedPair>,
) -> Result<(), ModelError> {
    let file = path.display().to_string();
    let malformed = |reason: String| ModelError::MalformedSrdf { file: file.clone(), reason };
    let text = std::fs::read_to_string(path).map_err(|e| malformed(format!("cannot read it: {e}")))?;
    let document = roxmltree::Document::parse(&text).map_err(|e| malformed(format!("not well-formed XML: {e}")))?;
    let root = document.root_element();
    if !root.has_tag_name("robot") {
        return Err(malformed(format!("the root element is <{}>, not <robot>", root.tag_name().name())));
    }
    for node in root.children().filter(|n| n.has_tag_name("disable_collisions")) {
        let line = document.text_pos_at(node.range().start).row;
        let link = |attribute: &str| {
            let name = node
                .attribute(attribute)
                .ok_or_else(|| malformed(format!("line {line}: <disable_collisions> has no `{attribute}`")))?;
            if !urdf.links.iter().any(|l| l.name == name) {
                return Err(ModelError::UnknownSrdfLink {
                    file: file.clone(),
                    line,
                    link: name.to_string(),
                    available: urdf.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", "),
                });
            }
            Ok(tree.host_of(name))
        };
        let (a, b) = (link("link1")?, link("link2")?);
        let (Some(a), Some(b)) = (a, b) else { continue };
        if a == b {
            continue;
        }
        let (a, b) = (&tree.chain[a.min(b)].name, &tree.chain[a.max(b)].name);
        if excluded.iter().any(|p| (&p.a, &p.b) == (a, b)) {
            continue;
        }
        let reason = ExclusionReason::Srdf(node.attribute("reason").unwrap_or_default().to_string());
        excluded.push(ExcludedPair { a: a.clone(), b: b.clone(), reason });
    }
    Ok(())
}
