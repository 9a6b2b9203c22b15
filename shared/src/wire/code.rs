//! Open enumerations (`docs/wire-format.md` §2, rule E1): a code on the wire that this version
//! does not name is kept as `Other(code)` instead of failing the frame, so a Description from a
//! later firmware (a new sensor kind, a new axis, a new encoding) still puts its known channels
//! into units. Encoded as the `u32` varint postcard gives a unit enum variant's index, so the
//! bytes are those of a plain enum.

/// An enumeration whose unknown codes are kept: `$name::Other(code)`.
macro_rules! open_enum {
    ($(#[$m:meta])* $name:ident { $($(#[$vm:meta])* $variant:ident = $code:literal,)* }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name {
            $($(#[$vm])* $variant,)*
            /// A code this version does not name (a later version's).
            Other(u32),
        }

        impl $name {
            /// The code on the wire.
            pub const fn code(self) -> u32 {
                match self {
                    $($name::$variant => $code,)*
                    $name::Other(c) => c,
                }
            }

            /// The value of a code on the wire.
            pub const fn from_code(c: u32) -> Self {
                match c {
                    $($code => $name::$variant,)*
                    c => $name::Other(c),
                }
            }
        }

        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_u32(self.code())
            }
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                <u32 as serde::Deserialize>::deserialize(d).map($name::from_code)
            }
        }
    };
}

pub(crate) use open_enum;
