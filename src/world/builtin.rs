//! The built-in worlds: the shipped world files (`worlds/*.ron`) and every file they reference,
//! compiled into the binary, so that `aibo-nav` works from any folder once installed.

/// A world compiled into the binary.
#[derive(Debug, PartialEq, Eq)]
pub struct BuiltInWorld {
    /// Its name on the command line (`--world tmaze-mirrored`), equal to the file's `name`.
    pub name: &'static str,
    /// The world file's text, as shipped in `worlds/`.
    pub ron: &'static str,
    /// The files the world references (`Texture::File` images, …): (name as written in the
    /// world file, bytes). The shipped worlds paint every texture, so these are empty today.
    pub files: &'static [(&'static str, &'static [u8])],
}

impl BuiltInWorld {
    /// One line about the world: the world file's first comment line.
    pub fn summary(&self) -> &'static str {
        self.ron
            .lines()
            .map(str::trim)
            .find_map(|l| l.strip_prefix("//"))
            .map_or("", str::trim)
    }

    /// The bytes of a file the world references, by the name the world file gives it.
    pub fn file(&self, reference: &str) -> Option<&'static [u8]> {
        self.files
            .iter()
            .find(|(name, _)| *name == reference)
            .map(|(_, bytes)| *bytes)
    }
}

/// Every built-in world; the first is the default (`--world` left out).
pub const BUILT_IN_WORLDS: &[BuiltInWorld] = &[
    BuiltInWorld {
        name: "tmaze",
        ron: include_str!("../../worlds/tmaze.ron"),
        files: &[],
    },
    BuiltInWorld {
        name: "tmaze-mirrored",
        ron: include_str!("../../worlds/tmaze-mirrored.ron"),
        files: &[],
    },
    BuiltInWorld {
        name: "empty",
        ron: include_str!("../../worlds/empty.ron"),
        files: &[],
    },
];

/// The built-in world of this name.
pub fn built_in(name: &str) -> Option<&'static BuiltInWorld> {
    BUILT_IN_WORLDS.iter().find(|w| w.name == name)
}

/// The built-in names, comma-separated, for messages.
pub(crate) fn built_in_names() -> String {
    BUILT_IN_WORLDS
        .iter()
        .map(|w| w.name)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;

    #[test]
    fn every_built_in_world_parses_under_its_own_name() {
        for b in BUILT_IN_WORLDS {
            let world = World::from_ron_str(b.ron, std::path::Path::new(b.name)).unwrap();
            assert_eq!(world.name, b.name);
            assert!(!b.summary().is_empty(), "{}", b.name);
        }
    }

    #[test]
    fn the_default_world_is_the_tmaze() {
        assert_eq!(BUILT_IN_WORLDS[0].name, crate::world::DEFAULT_WORLD);
        assert!(built_in("no-such").is_none());
    }
}
