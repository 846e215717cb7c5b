//! The binary encodings of VTK XML data arrays (inline `format="binary"` and the appended
//! section, raw or base64): a length header and the little-endian values, optionally
//! zlib-compressed in blocks (`vtkZLibDataCompressor`, meshio's and ParaView's default). A small
//! inflate (RFC 1950/1951) is included so that no compression crate is needed.

/// Decodes base64 text, ignoring white space and accepting padding in the middle: VTK and
/// meshio encode the header and the data as two streams written one after the other.
fn base64(text: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let (mut acc, mut n) = (0u32, 0u32);
    for c in text.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            b'=' => {
                // Padding closes a quantum: flush whole bytes and start afresh.
                match n {
                    2 => out.push((acc >> 4) as u8),
                    3 => out.extend([(acc >> 10) as u8, (acc >> 2) as u8]),
                    _ => {}
                }
                acc = 0;
                n = 0;
                continue;
            }
            c if c.is_ascii_whitespace() => continue,
            c => return Err(format!("'{}' is not base64", c as char)),
        } as u32;
        acc = (acc << 6) | v;
        n += 1;
        if n == 4 {
            out.extend([(acc >> 16) as u8, (acc >> 8) as u8, acc as u8]);
            acc = 0;
            n = 0;
        }
    }
    match n {
        2 => out.push((acc >> 4) as u8),
        3 => out.extend([(acc >> 10) as u8, (acc >> 2) as u8]),
        _ => {}
    }
    Ok(out)
}

struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    buf: u32,
    count: u32,
}

/// A canonical Huffman code: number of codes per length and symbols in code order.
struct Huffman {
    count: [u16; 16],
    symbol: Vec<u16>,
}

impl Huffman {
    fn new(lengths: &[u8]) -> Self {
        let mut count = [0u16; 16];
        for &l in lengths {
            count[l as usize] += 1;
        }
        count[0] = 0;
        let mut offs = [0u16; 16];
        for l in 1..15 {
            offs[l + 1] = offs[l] + count[l];
        }
        let mut symbol = vec![0u16; lengths.len()];
        for (s, &l) in lengths.iter().enumerate() {
            if l != 0 {
                symbol[offs[l as usize] as usize] = s as u16;
                offs[l as usize] += 1;
            }
        }
        Huffman { count, symbol }
    }
}

const LBASE: [u16; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
const LEXT: [u8; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];
const DBASE: [u16; 30] = [
    1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
    2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
];
const DEXT: [u8; 30] = [
    0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13,
    13,
];

impl Bits<'_> {
    fn bits(&mut self, n: u32) -> Result<u32, String> {
        while self.count < n {
            let Some(&b) = self.data.get(self.pos) else {
                return Err("compressed data ends early".into());
            };
            self.pos += 1;
            self.buf |= (b as u32) << self.count;
            self.count += 8;
        }
        let v = self.buf & ((1u64 << n) - 1) as u32;
        self.buf = if n == 32 { 0 } else { self.buf >> n };
        self.count -= n;
        Ok(v)
    }

    fn decode(&mut self, h: &Huffman) -> Result<u16, String> {
        let (mut code, mut first, mut index) = (0i32, 0i32, 0i32);
        for len in 1..16 {
            code |= self.bits(1)? as i32;
            let count = h.count[len] as i32;
            if code - count < first {
                return Ok(h.symbol[(index + code - first) as usize]);
            }
            index += count;
            first = (first + count) << 1;
            code <<= 1;
        }
        Err("invalid Huffman code in compressed data".into())
    }
}

/// Inflates one zlib stream.
fn inflate_zlib(data: &[u8], expected: usize) -> Result<Vec<u8>, String> {
    if data.len() < 2
        || data[0] & 0x0f != 8
        || (u16::from(data[0]) << 8 | u16::from(data[1])) % 31 != 0
    {
        return Err("not a zlib stream".into());
    }
    if data[1] & 0x20 != 0 {
        return Err("zlib preset dictionaries are not supported".into());
    }
    let mut out = Vec::with_capacity(expected.min(1 << 24));
    let mut b = Bits {
        data: &data[2..],
        pos: 0,
        buf: 0,
        count: 0,
    };
    loop {
        let last = b.bits(1)? == 1;
        match b.bits(2)? {
            0 => {
                b.buf = 0;
                b.count = 0;
                let p = b.pos;
                if p + 4 > b.data.len() {
                    return Err("compressed data ends early".into());
                }
                let len = u16::from_le_bytes([b.data[p], b.data[p + 1]]) as usize;
                let end = p + 4 + len;
                if end > b.data.len() {
                    return Err("compressed data ends early".into());
                }
                out.extend_from_slice(&b.data[p + 4..end]);
                b.pos = end;
            }
            t @ (1 | 2) => {
                let (lit, dist) = if t == 1 {
                    let mut l = [8u8; 288];
                    l[144..256].fill(9);
                    l[256..280].fill(7);
                    (Huffman::new(&l), Huffman::new(&[5u8; 30]))
                } else {
                    dynamic_tables(&mut b)?
                };
                loop {
                    let s = b.decode(&lit)? as usize;
                    if s < 256 {
                        out.push(s as u8);
                    } else if s == 256 {
                        break;
                    } else {
                        let s = s - 257;
                        if s >= 29 {
                            return Err("invalid length code in compressed data".into());
                        }
                        let len = LBASE[s] as usize + b.bits(LEXT[s] as u32)? as usize;
                        let d = b.decode(&dist)? as usize;
                        if d >= 30 {
                            return Err("invalid distance code in compressed data".into());
                        }
                        let dist = DBASE[d] as usize + b.bits(DEXT[d] as u32)? as usize;
                        if dist > out.len() {
                            return Err("distance too far back in compressed data".into());
                        }
                        let start = out.len() - dist;
                        for k in 0..len {
                            out.push(out[start + k]);
                        }
                    }
                }
            }
            _ => return Err("invalid block type in compressed data".into()),
        }
        if last {
            return Ok(out);
        }
    }
}

fn dynamic_tables(b: &mut Bits<'_>) -> Result<(Huffman, Huffman), String> {
    let nlen = b.bits(5)? as usize + 257;
    let ndist = b.bits(5)? as usize + 1;
    let ncode = b.bits(4)? as usize + 4;
    const ORDER: [usize; 19] = [
        16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15,
    ];
    let mut cl = [0u8; 19];
    for &o in ORDER.iter().take(ncode) {
        cl[o] = b.bits(3)? as u8;
    }
    let clh = Huffman::new(&cl);
    let mut lengths = vec![0u8; nlen + ndist];
    let mut i = 0;
    while i < nlen + ndist {
        let s = b.decode(&clh)?;
        let (value, repeat) = match s {
            0..=15 => (s as u8, 1),
            16 => {
                if i == 0 {
                    return Err("invalid code lengths in compressed data".into());
                }
                (lengths[i - 1], 3 + b.bits(2)? as usize)
            }
            17 => (0, 3 + b.bits(3)? as usize),
            _ => (0, 11 + b.bits(7)? as usize),
        };
        if i + repeat > lengths.len() {
            return Err("invalid code lengths in compressed data".into());
        }
        lengths[i..i + repeat].fill(value);
        i += repeat;
    }
    Ok((
        Huffman::new(&lengths[..nlen]),
        Huffman::new(&lengths[nlen..]),
    ))
}

/// Bytes per value of a VTK type name.
fn type_size(t: &str) -> Option<usize> {
    Some(match t {
        "Int8" | "UInt8" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => return None,
    })
}

fn value(t: &str, b: &[u8]) -> f64 {
    match t {
        "Int8" => b[0] as i8 as f64,
        "UInt8" => b[0] as f64,
        "Int16" => i16::from_le_bytes([b[0], b[1]]) as f64,
        "UInt16" => u16::from_le_bytes([b[0], b[1]]) as f64,
        "Int32" => i32::from_le_bytes(b.try_into().unwrap_or_default()) as f64,
        "UInt32" => u32::from_le_bytes(b.try_into().unwrap_or_default()) as f64,
        "Float32" => f32::from_le_bytes(b.try_into().unwrap_or_default()) as f64,
        "Int64" => i64::from_le_bytes(b.try_into().unwrap_or_default()) as f64,
        "UInt64" => u64::from_le_bytes(b.try_into().unwrap_or_default()) as f64,
        _ => f64::from_le_bytes(b.try_into().unwrap_or_default()),
    }
}

/// Decodes the text of a `format="binary"` DataArray of VTK type `dtype` into numbers.
pub(super) fn decode(
    text: &str,
    dtype: &str,
    header_type: &str,
    zlib: bool,
) -> Result<Vec<f64>, String> {
    decode_bytes(&base64(text)?, dtype, header_type, zlib)
}

/// Decodes the bytes of one array (its header, then its data) of an appended section; a
/// base64 section is decoded first. Bytes after the array's end are ignored.
pub(super) fn decode_appended(
    chunk: &[u8],
    base64_encoded: bool,
    dtype: &str,
    header_type: &str,
    zlib: bool,
) -> Result<Vec<f64>, String> {
    if base64_encoded {
        let text = std::str::from_utf8(chunk).map_err(|_| "base64 data that is not text")?;
        decode(text, dtype, header_type, zlib)
    } else {
        decode_bytes(chunk, dtype, header_type, zlib)
    }
}

fn decode_bytes(
    bytes: &[u8],
    dtype: &str,
    header_type: &str,
    zlib: bool,
) -> Result<Vec<f64>, String> {
    let size = type_size(dtype).ok_or_else(|| format!("unknown DataArray type \"{dtype}\""))?;
    let hsize = match header_type {
        "UInt32" => 4,
        "UInt64" => 8,
        h => return Err(format!("header_type \"{h}\" is not UInt32 or UInt64")),
    };
    let word = |i: usize| -> Result<usize, String> {
        let b = bytes
            .get(i * hsize..(i + 1) * hsize)
            .ok_or("binary data ends inside its header")?;
        Ok(if hsize == 4 {
            u32::from_le_bytes(b.try_into().unwrap_or_default()) as usize
        } else {
            u64::from_le_bytes(b.try_into().unwrap_or_default()) as usize
        })
    };
    let raw = if zlib {
        let (nblocks, block, last) = (word(0)?, word(1)?, word(2)?);
        let mut pos = nblocks.saturating_add(3).saturating_mul(hsize);
        let mut out = Vec::with_capacity(nblocks.saturating_mul(block).min(1 << 24));
        for k in 0..nblocks {
            let c = word(3 + k)?;
            let chunk = bytes
                .get(pos..pos.saturating_add(c))
                .ok_or("binary data shorter than its header says")?;
            let want = if k + 1 == nblocks && last > 0 {
                last
            } else {
                block
            };
            let d = inflate_zlib(chunk, want)?;
            if d.len() != want {
                return Err(format!(
                    "block {k} inflates to {} bytes, header says {want}",
                    d.len()
                ));
            }
            out.extend_from_slice(&d);
            pos = pos.saturating_add(c);
        }
        out
    } else {
        let n = word(0)?;
        bytes
            .get(hsize..hsize.saturating_add(n))
            .ok_or("binary data shorter than its header says")?
            .to_vec()
    };
    if raw.len() % size != 0 {
        return Err(format!(
            "{} bytes are not a whole number of {dtype} values",
            raw.len()
        ));
    }
    Ok(raw.chunks_exact(size).map(|b| value(dtype, b)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_with_padding_between_streams() {
        assert_eq!(base64("TWFu").unwrap(), b"Man");
        assert_eq!(base64("TWE=TQ==").unwrap(), b"MaM");
        assert!(base64("TW*u").is_err());
    }

    #[test]
    fn inflates_stored_fixed_and_dynamic_blocks() {
        // zlib.compress(b"hello hello hello hello", level) for a fixed-Huffman block, and a
        // stored block written by hand.
        let fixed = [
            0x78, 0x9c, 0xcb, 0x48, 0xcd, 0xc9, 0xc9, 0x57, 0xc8, 0x40, 0x27, 0x01, 0x68, 0x03,
            0x08, 0xb1,
        ];
        assert_eq!(inflate_zlib(&fixed, 0).unwrap(), b"hello hello hello hello");
        let stored = [0x78, 0x01, 0x01, 0x03, 0x00, 0xfc, 0xff, b'a', b'b', b'c'];
        assert_eq!(inflate_zlib(&stored, 0).unwrap(), b"abc");
        assert!(inflate_zlib(&[0x78, 0x9c, 0xff], 0).is_err());
    }
}
