//! Base64 (RFC 4648) for glTF `data:` URIs: a decoder that accepts the
//! standard and URL-safe alphabets with or without padding, and a standard,
//! padded encoder.

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

fn value(c: u8) -> Option<u32> {
    Some(u32::from(match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' | b'-' => 62,
        b'/' | b'_' => 63,
        _ => return None,
    }))
}

/// Decodes base64 text, or gives the offset of the first invalid byte.
pub(super) fn decode(text: &[u8]) -> Result<Vec<u8>, usize> {
    let data = match text.iter().position(|&c| c == b'=') {
        Some(p) => {
            // Padding: at most two '=', only at the end.
            let pad = &text[p..];
            if pad.len() > 2 || pad.iter().any(|&c| c != b'=') || (p + pad.len()) % 4 != 0 {
                return Err(p);
            }
            &text[..p]
        }
        None => text,
    };
    if data.len() % 4 == 1 {
        return Err(data.len());
    }
    let mut out = Vec::with_capacity(data.len() / 4 * 3 + 2);
    for (c, chunk) in data.chunks(4).enumerate() {
        let mut acc = 0u32;
        for (i, &ch) in chunk.iter().enumerate() {
            acc = (acc << 6) | value(ch).ok_or(4 * c + i)?;
        }
        acc <<= 6 * (4 - chunk.len() as u32);
        let bytes = acc.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Ok(out)
}

/// Encodes bytes as padded standard base64.
pub(super) fn encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let mut b = [0u8; 3];
        b[..chunk.len()].copy_from_slice(chunk);
        let acc = u32::from_be_bytes([0, b[0], b[1], b[2]]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(acc >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc4648_vectors() {
        let cases: [(&[u8], &str); 7] = [
            (b"", ""),
            (b"f", "Zg=="),
            (b"fo", "Zm8="),
            (b"foo", "Zm9v"),
            (b"foob", "Zm9vYg=="),
            (b"fooba", "Zm9vYmE="),
            (b"foobar", "Zm9vYmFy"),
        ];
        for (raw, text) in cases {
            assert_eq!(encode(raw), text);
            assert_eq!(decode(text.as_bytes()).unwrap(), raw);
            assert_eq!(decode(text.trim_end_matches('=').as_bytes()).unwrap(), raw);
        }
    }

    #[test]
    fn all_bytes_round_trip_and_url_safe_decodes() {
        let raw: Vec<u8> = (0..=255).collect();
        let text = encode(&raw);
        assert_eq!(decode(text.as_bytes()).unwrap(), raw);
        let url = text.replace('+', "-").replace('/', "_");
        assert_eq!(decode(url.as_bytes()).unwrap(), raw);
    }

    #[test]
    fn rejects_garbage() {
        assert_eq!(decode(b"Zm9v!A"), Err(4));
        assert_eq!(decode(b"Z"), Err(1));
        assert!(decode(b"Zg=a").is_err());
        assert!(decode(b"Zg===").is_err());
        assert!(decode(b"Zm9=").is_ok());
    }
}
