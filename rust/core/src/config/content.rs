//! The entries of a table read before its `kind` tag, kept to be read again
//! once the tag is known (a hand-built table may give `kind` anywhere).
//!
//! A kept entry is read again from [`Content`], a copy of its value that
//! can be deserialized as any type. An error in it carries the entry's key
//! at the front of its message ([`at_key`]), and [`split_path`] moves that
//! key into the error's field path, so the path is the same whether `kind`
//! came first or not.

use serde::de::{self, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// Opens and closes the field path a kept entry puts at the front of an
/// error's message.
const MARK: char = '\u{1}';

/// How a Python input (pythonize) begins the error of an int it cannot
/// convert; such a value is kept as [`Content::Unreadable`].
pub const OVERFLOW: &str = "OverflowError: ";

/// A value as read from any self-describing input.
#[derive(Debug, Clone, PartialEq)]
pub enum Content {
    Bool(bool),
    I64(i64),
    U64(u64),
    /// An integer beyond 64 bits.
    Big(i128),
    /// A value the input could not read as any type (a Python int beyond
    /// 128 bits): the input's error, given again when the value is read.
    Unreadable(String),
    F64(f64),
    Str(String),
    None,
    Some(Box<Content>),
    Seq(Vec<Content>),
    Map(Vec<(Content, Content)>),
}

impl<'de> Deserialize<'de> for Content {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Content;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a value")
            }
            fn visit_bool<E>(self, v: bool) -> Result<Content, E> {
                Ok(Content::Bool(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Content, E> {
                Ok(Content::I64(v))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Content, E> {
                Ok(Content::U64(v))
            }
            fn visit_i128<E>(self, v: i128) -> Result<Content, E> {
                Ok(match (i64::try_from(v), u64::try_from(v)) {
                    (Ok(v), _) => Content::I64(v),
                    (_, Ok(v)) => Content::U64(v),
                    _ => Content::Big(v),
                })
            }
            fn visit_u128<E: de::Error>(self, v: u128) -> Result<Content, E> {
                match i128::try_from(v) {
                    Ok(v) => self.visit_i128(v),
                    Err(_) => Err(E::custom(format!(
                        "must be an integer in [-2**63, 2**63), got {v}"
                    ))),
                }
            }
            fn visit_f64<E>(self, v: f64) -> Result<Content, E> {
                Ok(Content::F64(v))
            }
            fn visit_str<E>(self, v: &str) -> Result<Content, E> {
                Ok(Content::Str(v.to_string()))
            }
            fn visit_string<E>(self, v: String) -> Result<Content, E> {
                Ok(Content::Str(v))
            }
            fn visit_unit<E>(self) -> Result<Content, E> {
                Ok(Content::None)
            }
            fn visit_none<E>(self) -> Result<Content, E> {
                Ok(Content::None)
            }
            fn visit_some<D: de::Deserializer<'de>>(self, d: D) -> Result<Content, D::Error> {
                Content::deserialize(d).map(|c| Content::Some(Box::new(c)))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Content, A::Error> {
                let mut out = Vec::new();
                while let Some(item) = seq.next_element()? {
                    out.push(item);
                }
                Ok(Content::Seq(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Content, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry()? {
                    out.push(entry);
                }
                Ok(Content::Map(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// [`Content`] read again as any type, with the error type `E` of the input.
pub struct ContentDeserializer<E> {
    content: Content,
    error: std::marker::PhantomData<E>,
}

impl<E> ContentDeserializer<E> {
    pub fn new(content: Content) -> Self {
        ContentDeserializer {
            content,
            error: std::marker::PhantomData,
        }
    }
}

impl<'de, E: de::Error> IntoDeserializer<'de, E> for Content {
    type Deserializer = ContentDeserializer<E>;
    fn into_deserializer(self) -> ContentDeserializer<E> {
        ContentDeserializer::new(self)
    }
}

impl<'de, E: de::Error> de::Deserializer<'de> for ContentDeserializer<E> {
    type Error = E;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, E> {
        match self.content {
            Content::Bool(v) => visitor.visit_bool(v),
            Content::I64(v) => visitor.visit_i64(v),
            Content::U64(v) => visitor.visit_u64(v),
            Content::Big(v) => visitor.visit_i128(v),
            Content::Unreadable(e) => Err(E::custom(e)),
            Content::F64(v) => visitor.visit_f64(v),
            Content::Str(v) => visitor.visit_string(v),
            Content::None => visitor.visit_none(),
            Content::Some(v) => visitor.visit_some(ContentDeserializer::<E>::new(*v)),
            Content::Seq(items) => {
                visitor.visit_seq(de::value::SeqDeserializer::new(items.into_iter()))
            }
            Content::Map(entries) => {
                visitor.visit_map(Kept::new(entries, Done::<E>(std::marker::PhantomData)))
            }
        }
    }

    fn deserialize_i64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, E> {
        match self.content {
            Content::Big(v) => Err(E::custom(format!(
                "must be an integer in [-2**63, 2**63), got {v}"
            ))),
            other => ContentDeserializer::<E>::new(other).deserialize_any(visitor),
        }
    }

    fn deserialize_u64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, E> {
        match self.content {
            Content::Big(v) => Err(E::custom(format!(
                "must be an integer in [0, 2**64), got {v}"
            ))),
            other => ContentDeserializer::<E>::new(other).deserialize_any(visitor),
        }
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, E> {
        match self.content {
            // An int beyond 128 bits read as a float, as the input says it.
            Content::Unreadable(e) if e.starts_with(OVERFLOW) => Err(E::custom(format!(
                "{OVERFLOW}int too large to convert to float"
            ))),
            other => ContentDeserializer::<E>::new(other).deserialize_any(visitor),
        }
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, E> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, E> {
        match self.content {
            Content::None => visitor.visit_none(),
            Content::Some(v) => visitor.visit_some(ContentDeserializer::<E>::new(*v)),
            other => visitor.visit_some(ContentDeserializer::<E>::new(other)),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, E> {
        visitor.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i128 u8 u16 u32 u128 char str string
        bytes byte_buf unit unit_struct seq tuple tuple_struct map struct enum
        identifier ignored_any
    }
}

/// A map with no entries, of the error type `E`: the end of a map read
/// from [`Content`].
pub struct Done<E>(std::marker::PhantomData<E>);

impl<'de, E: de::Error> MapAccess<'de> for Done<E> {
    type Error = E;
    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        _seed: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        Ok(None)
    }
    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        _seed: V,
    ) -> Result<V::Value, Self::Error> {
        Err(de::Error::custom("no value"))
    }
}

/// The entries of a table kept to be read again: (key, value) pairs.
pub type Entries = Vec<(Content, Content)>;

/// The kept entries, then the rest of the map `rest`. An error in a kept
/// entry carries its key (`at_key`).
pub struct Kept<A> {
    kept: std::vec::IntoIter<(Content, Content)>,
    value: Option<(String, Content)>,
    rest: A,
}

impl<A> Kept<A> {
    pub fn new(kept: Entries, rest: A) -> Self {
        Kept {
            kept: kept.into_iter(),
            value: None,
            rest,
        }
    }
}

/// The text of a key for a path.
fn key_text(key: &Content) -> String {
    match key {
        Content::Str(s) => s.clone(),
        Content::I64(v) => v.to_string(),
        Content::U64(v) => v.to_string(),
        Content::Big(v) => v.to_string(),
        other => format!("{other:?}"),
    }
}

/// `error` as met in the entry `key`: its message led by the field path.
fn at_key<E: de::Error>(key: &str, error: impl fmt::Display) -> E {
    let message = error.to_string();
    let (inner, rest) = split_path(&message);
    let path = match inner {
        Some(inner) => format!("{key}.{inner}"),
        None => key.to_string(),
    };
    E::custom(format!("{MARK}{path}{MARK}{rest}"))
}

/// A message led by the path of a kept entry ([`at_key`]): the path and the
/// message after it; no path: the message as it is.
pub fn split_path(message: &str) -> (Option<&str>, &str) {
    if let Some(rest) = message.strip_prefix(MARK) {
        if let Some((path, rest)) = rest.split_once(MARK) {
            return (Some(path), rest);
        }
    }
    (None, message)
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Kept<A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        match self.kept.next() {
            Some((key, value)) => {
                let text = key_text(&key);
                let out = seed
                    .deserialize(ContentDeserializer::<A::Error>::new(key))
                    .map_err(|e| at_key::<A::Error>(&text, e))?;
                self.value = Some((text, value));
                Ok(Some(out))
            }
            None => self.rest.next_key_seed(seed),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        match self.value.take() {
            Some((key, value)) => seed
                .deserialize(ContentDeserializer::<A::Error>::new(value))
                .map_err(|e| at_key::<A::Error>(&key, e)),
            None => self.rest.next_value_seed(seed),
        }
    }
}
