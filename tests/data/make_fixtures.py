#!/usr/bin/env python3
"""Writes the DEM fixtures of tests/dem_files.rs with GDAL itself (rasterio's
wheel bundles GDAL). CI does not run this: the files it writes are checked in.

    pip install rasterio
    cargo run --release -- terrain --kind crater --seed 1 --size-m 4 \
        --resolution-m 0.1 --out tests/data/crater40.asc
    python3 tests/data/make_fixtures.py

Every file derives from crater40.asc, a 40 x 40 crater at 0.1 m written by
slipnav. The tests plan on each file and compare with the plan on the
reference it names (crater40.asc, or a rounded copy computed in the test).
"""

import os
import re
import warnings

import numpy as np
import rasterio
import rasterio.shutil
from rasterio.crs import CRS
from rasterio.transform import Affine

warnings.simplefilter("ignore")  # NotGeoreferencedWarning for the plain files
HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "gdal")
US_FOOT_M = 1200.0 / 3937.0

with rasterio.open(os.path.join(HERE, "crater40.asc")) as src:
    Z = src.read(1)  # float32, northernmost row first
    BASE = src.transform  # 0.1 m cells, north up
ROWS, COLS = Z.shape
RES = BASE.a


def write(name, data, dtype=None, transform=BASE, crs=None, nodata=None, bands=None,
          scales=None, offsets=None, units=None, mask=None, tags=None, **options):
    """One GTiff written by GDAL; `bands` overrides `data` with several bands."""
    stack = np.stack(bands) if bands is not None else data[None]
    dtype = dtype or stack.dtype
    profile = dict(driver="GTiff", width=stack.shape[2], height=stack.shape[1], count=stack.shape[0],
                   dtype=dtype, transform=transform, crs=crs, nodata=nodata, **options)
    path = os.path.join(OUT, name)
    with rasterio.Env(GDAL_TIFF_INTERNAL_MASK=True):
        with rasterio.open(path, "w", **profile) as dst:
            if tags:
                dst.update_tags(**tags)
            dst.write(stack.astype(dtype))
            if scales is not None:
                dst.scales = scales
            if offsets is not None:
                dst.offsets = offsets
            if units is not None:
                dst.units = units
            if mask is not None:
                dst.write_mask(mask)
    return path


def main():
    os.makedirs(OUT, exist_ok=True)
    for f in os.listdir(OUT):
        os.remove(os.path.join(OUT, f))

    # --- lossless variants of the crater: the identical plan ---------------
    write("f32_strips.tif", Z)
    write("f64_deflate.tif", Z, dtype="float64", compress="deflate")
    write("f32_lzw_strips.tif", Z, compress="lzw", blockysize=7)
    write("f32_packbits.tif", Z, compress="packbits")
    write("f32_deflate_pred2.tif", Z, compress="deflate", predictor=2)
    write("f32_deflate_pred3.tif", Z, compress="deflate", predictor=3)
    write("f64_lzw_pred3_tiled16.tif", Z, dtype="float64", compress="lzw", predictor=3,
          tiled=True, blockxsize=16, blockysize=16)
    write("f32_bigendian.tif", Z, compress="deflate", predictor=3, ENDIANNESS="BIG")
    write("f32_bigtiff.tif", Z, compress="deflate", BIGTIFF="YES")
    write("f32_zstd.tif", Z, compress="zstd")
    write("f32_zstd_pred3_tiled32.tif", Z, compress="zstd", predictor=3, tiled=True,
          blockxsize=32, blockysize=32)
    write("f32_pixelispoint.tif", Z, crs=CRS.from_epsg(32633), tags={"AREA_OR_POINT": "Point"},
          transform=Affine(RES, 0, 500000.0, 0, -RES, 4100000.0))
    # A metric projected CRS with a real-world origin (reported, not planned on).
    write("f32_utm.tif", Z, crs=CRS.from_epsg(32633), compress="deflate",
          transform=Affine(RES, 0, 500000.0, 0, -RES, 4100000.0))
    # COG (LZW is the COG driver's default) with overviews and 16 px tiles.
    tmp = write("cog_src.tif", Z, crs=CRS.from_epsg(32633),
                transform=Affine(RES, 0, 500000.0, 0, -RES, 4100000.0))
    rasterio.shutil.copy(tmp, os.path.join(OUT, "f32_cog.tif"), driver="COG",
                         BLOCKSIZE=16, OVERVIEW_RESAMPLING="average")
    os.remove(tmp)
    # South-up: row 0 is the southernmost, positive y pixel size
    # (GDAL writes a ModelTransformationTag for it).
    write("f32_southup.tif", Z[::-1], crs=CRS.from_epsg(32633),
          transform=Affine(RES, 0, 500000.0, 0, RES, 4100000.0 - ROWS * RES))

    # --- no-data: NaN and -9999 mark the same holes -------------------------
    holes = Z.copy()
    holes[10:14, 4:8] = np.nan
    write("holes_nan.tif", holes, nodata=float("nan"), compress="deflate")
    write("holes_9999.tif", np.where(np.isnan(holes), -9999.0, holes), nodata=-9999.0,
          compress="lzw", predictor=3)
    with rasterio.open(os.path.join(OUT, "holes_gdal.asc"), "w", driver="AAIGrid",
                       width=COLS, height=ROWS, count=1, dtype="float32", transform=BASE,
                       nodata=-9999.0, SIGNIFICANT_DIGITS=9) as dst:
        dst.write(np.where(np.isnan(holes), -9999.0, holes).astype("float32")[None])
    # A no-data value that is not exact in float32: 0.001 marks a hole.
    inexact = Z.copy()
    inexact[20:22, 20:22] = np.float32(0.001)
    write("nodata_inexact.tif", inexact, nodata=0.001)

    # --- an internal mask (no no-data value): zero under the masked cells ---
    mask = np.full(Z.shape, 255, dtype="uint8")
    mask[10:14, 4:8] = 0
    write("f32_mask.tif", Z, compress="deflate", mask=mask)

    # --- scaled integers and a scaled float --------------------------------
    write("i16_cm.tif", np.round(Z.astype("float64") * 100.0), dtype="int16",
          scales=[0.01], offsets=[0.0], compress="deflate", predictor=2)
    write("u16_mm_offset.tif", np.round((Z.astype("float64") + 1.0) * 1000.0), dtype="uint16",
          scales=[0.001], offsets=[-1.0], compress="lzw", predictor=2, tiled=True,
          blockxsize=16, blockysize=16)
    write("f32_scale_offset.tif", ((Z.astype("float64") - 10.0) / 2.0).astype("float32"),
          scales=[2.0], offsets=[10.0], compress="deflate")
    # Half floats: GDAL 3.10 writes a Float32 band with NBITS=16 as float16.
    write("f16.tif", Z, NBITS=16, compress="deflate")
    write("f32_units_cm.tif", Z * np.float32(100.0), units=["cm"], compress="deflate")

    # --- CRS units ----------------------------------------------------------
    ft = RES / US_FOOT_M
    write("f64_ftus_2227.tif", Z.astype("float64") / US_FOOT_M, dtype="float64",
          crs=CRS.from_epsg(2227), transform=Affine(ft, 0, 6000000.0, 0, -ft, 2000000.0))
    # Compound CRS: horizontal US survey feet, heights in metres (NAVD88 m).
    write("f32_ftus_2227_navd88m.tif", Z, crs=CRS.from_string("EPSG:2227+5703"),
          transform=Affine(ft, 0, 6000000.0, 0, -ft, 2000000.0))
    write("f32_ftus_2227_navd88ftus.tif", Z / np.float32(US_FOOT_M), crs=CRS.from_string("EPSG:2227+6360"),
          transform=Affine(ft, 0, 6000000.0, 0, -ft, 2000000.0))
    # GeoTIFF 1.1 keys name the CRS by code only (no ProjLinearUnitsGeoKey).
    write("f32_utm_geotiff11.tif", Z, crs=CRS.from_epsg(32633), GEOTIFF_VERSION="1.1",
          transform=Affine(RES, 0, 500000.0, 0, -RES, 4100000.0))
    write("f32_nad27_geotiff11.tif", Z, crs=CRS.from_epsg(26743), GEOTIFF_VERSION="1.1",
          transform=Affine(ft, 0, 2000000.0, 0, -ft, 500000.0))
    write("f32_epsg4326.tif", Z, crs=CRS.from_epsg(4326),
          transform=Affine(0.0000009, 0, 13.0, 0, -0.0000009, 52.0))
    write("f32_rotated.tif", Z, crs=CRS.from_epsg(32633),
          transform=Affine(RES * 0.9659, -RES * 0.2588, 500000.0, RES * 0.2588, RES * 0.9659,
                           4100000.0) * Affine.scale(1, -1))

    # --- several bands ------------------------------------------------------
    other = np.zeros_like(Z)
    write("two_band_planar.tif", None, bands=[other, Z], interleave="band", compress="deflate")
    write("two_band_pixel.tif", None, bands=[Z, other], interleave="pixel", compress="lzw")

    # --- refused compressions ----------------------------------------------
    write("f32_lzma.tif", Z, compress="lzma")
    write("f32_lerc.tif", Z, compress="lerc")

    # --- a valid DEM above tiff's 256 MiB default decode limit --------------
    big = 8200
    with rasterio.open(os.path.join(OUT, "big_8200_zstd.tif"), "w", driver="GTiff",
                       width=big, height=big, count=1, dtype="float32", compress="zstd",
                       tiled=True, blockxsize=512, blockysize=512, ZSTD_LEVEL=19,
                       transform=Affine(RES, 0, 0, 0, -RES, big * RES)) as dst:
        dst.write(np.zeros((1, big, big), dtype="float32"))

    # --- tiled LZW: every sample type and predictor, 16 and 32 px tiles -----
    # (tiff 0.11's LZW reader failed on some partial edge tiles; the
    # reference is the same samples uncompressed in strips.)
    rng = np.random.default_rng(1)
    unit = (Z - Z.min()) / (Z.max() - Z.min())  # 0..1
    noise = rng.random(Z.shape)
    small = (slice(8, 32), slice(8, 32))  # 24 x 24 for the 8-byte types
    kinds = {
        "uint8": (0, 255), "int8": (-128, 127), "uint16": (0, 65535),
        "int16": (-32768, 32767), "uint32": (0, 4e9), "int32": (-2e9, 2e9),
        "uint64": (0, 1.8e19), "int64": (-9e18, 9e18), "float32": None, "float64": None,
    }
    for dtype, span in kinds.items():
        if span is None:
            raw = (Z.astype("float64") + 1e-3 * noise).astype(dtype)
        else:
            lo, hi = span
            raw = np.clip(lo + (hi - lo) * (0.9 * unit + 0.1 * noise), lo, hi)
            raw = np.round(raw).astype("float64").astype(dtype) if dtype not in (
                "uint64", "int64") else (lo + (hi - lo) * (0.9 * unit + 0.1 * noise)).astype(dtype)
        if dtype.endswith("64"):
            raw = raw[small]
        write(f"lzw_{dtype}_plain.tif", raw, dtype=dtype)
        predictors = [1, 2, 3] if dtype.startswith("float") else [1, 2]
        for predictor in predictors:
            for tile in (16, 32):
                write(f"lzw_{dtype}_p{predictor}_t{tile}.tif", raw, dtype=dtype, compress="lzw",
                      predictor=predictor, tiled=True, blockxsize=tile, blockysize=tile)
    half = (Z.astype("float64") + 1e-3 * noise).astype("float32")
    write("lzw_float16_plain.tif", half, NBITS=16)
    for predictor in (1, 2, 3):
        write(f"lzw_float16_p{predictor}_t16.tif", half, NBITS=16, compress="lzw",
              predictor=predictor, tiled=True, blockxsize=16, blockysize=16)

    # --- ASCII grids: GDAL's own, and the variants other tools write -------
    gdal_asc = os.path.join(OUT, "crater_gdal.asc")
    with rasterio.open(gdal_asc, "w", driver="AAIGrid", width=COLS, height=ROWS, count=1,
                       dtype="float32", transform=BASE, SIGNIFICANT_DIGITS=9) as dst:
        dst.write(Z[None])
    text = open(gdal_asc).read()
    header, _, body = text.partition("cellsize")
    size_line, _, data = body.partition("\n")
    # dx / dy with dx = dy (GDAL writes these when it is not forced to cellsize)
    open(os.path.join(OUT, "crater_dxdy.asc"), "w").write(
        header + f"dx {RES}\ndy {RES}\n" + data)
    open(os.path.join(OUT, "crater_bom.asc"), "w", encoding="utf-8-sig").write(text)
    open(os.path.join(OUT, "crater_decimal_comma.asc"), "w").write(
        header + "cellsize 0,1\n" + data)
    centre = re.sub(r"xllcorner\s+(\S+)", lambda m: f"xllcenter {float(m.group(1)) + RES / 2}", text)
    open(os.path.join(OUT, "crater_mixed_registration.asc"), "w").write(centre)
    for f in os.listdir(OUT):
        if f.endswith(".prj") or f.endswith(".aux.xml"):
            os.remove(os.path.join(OUT, f))


if __name__ == "__main__":
    main()
