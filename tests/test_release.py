"""Release areas: masks, rasters, polygons, LandslideProbability; thickness conventions, volumes."""

import json

import numpy as np
import pyproj
import pytest
import shapefile
from landlab import NodeStatus
from landlab import RasterModelGrid
from landlab.components import LandslideProbability
from landlab.io import esri_ascii

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow import runner
from landlab_granularflow.io import Raster
from landlab_granularflow.io import read_dem
from landlab_granularflow.io import set_crs
from landlab_granularflow.io.vector import ReprojectedWarning
from landlab_granularflow.release import nodes_in_polygon
from landlab_granularflow.release import place_release
from landlab_granularflow.release import release_from_landslide_probability
from landlab_granularflow.release import release_from_mask
from landlab_granularflow.release import release_from_polygon
from landlab_granularflow.release import release_from_raster
from landlab_granularflow.release import slope_cosine

COS30 = np.cos(np.radians(30.0))


def plane_30(shape=(7, 9), dx=2.0):
    """A plane falling towards +x at 30 degrees."""
    grid = RasterModelGrid(shape, xy_spacing=dx)
    grid.add_field("topographic__elevation", -np.tan(np.radians(30.0)) * grid.x_of_node)
    return grid


def bumpy(shape=(9, 11), dx=3.0):
    """A curved, asymmetric DEM with two closed nodes inside."""
    grid = RasterModelGrid(shape, xy_spacing=dx, xy_of_lower_left=(100.0, 50.0))
    x, y = grid.x_of_node - 100.0, grid.y_of_node - 50.0
    z = 0.02 * (x - 12.0) ** 2 + 0.4 * y + 0.01 * x * y - 0.6 * x
    grid.add_field("topographic__elevation", z)
    grid.status_at_node[[30, 31]] = NodeStatus.CLOSED
    return grid


def component_volume(grid, **kwargs):
    return ShallowGranularFlow(grid, **kwargs).total_volume


# -- conventions and volumes ---------------------------------------------------


def test_cosine_of_the_30_degree_plane():
    np.testing.assert_allclose(slope_cosine(plane_30()), COS30, rtol=0, atol=1e-14)


def test_vertical_thickness_is_multiplied_by_cos30():
    grid = plane_30()
    mask = grid.x_of_node < 9.0
    core = grid.status_at_node == NodeStatus.CORE
    released = mask & core
    n = np.count_nonzero(released)
    assert n == 4 * 5  # x = 2, 4, 6, 8 on 5 core rows

    volume = release_from_mask(grid, mask, 2.0, thickness_is="vertical")
    depth = grid.at_node["granular_flow__depth"]
    np.testing.assert_allclose(depth[released], 2.0 * COS30, rtol=1e-14)
    assert np.all(depth[~released] == 0.0)
    assert volume == pytest.approx(n * 2.0 * 4.0, rel=1e-14)  # vertical thickness x dA
    assert volume == pytest.approx(component_volume(grid), rel=1e-12, abs=0)

    volume = release_from_mask(grid, mask, 2.0, thickness_is="bed_normal")
    np.testing.assert_array_equal(depth[released], 2.0)
    assert volume == pytest.approx(n * 2.0 / COS30 * 4.0, rel=1e-14)
    assert volume == pytest.approx(component_volume(grid), rel=1e-12, abs=0)


@pytest.mark.parametrize("thickness_is", ["bed_normal", "vertical"])
def test_volume_equals_total_volume_on_a_curved_dem(thickness_is):
    grid = bumpy()
    thickness = 0.5 + (0.1 * np.arange(grid.number_of_nodes)) % 1.7
    volume = place_release(grid, thickness, thickness_is=thickness_is)
    assert volume > 0.0
    assert volume == pytest.approx(component_volume(grid), rel=1e-12, abs=0)
    cosine = slope_cosine(grid)
    core = grid.core_nodes
    assert cosine[core].min() < 0.9  # the test means something: the slope varies
    if thickness_is == "vertical":
        assert volume == pytest.approx(thickness[core].sum() * 9.0, rel=1e-12)
    else:
        np.testing.assert_array_equal(grid.at_node["granular_flow__depth"][core], thickness[core])


def test_reference_plane_mode():
    grid = RasterModelGrid((5, 8), xy_spacing=1.0)
    grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    grid.add_zeros("topographic__elevation", at="node")
    volume = release_from_mask(
        grid, grid.x_of_node == 2.0, 1.0, thickness_is="vertical", reference_slope=30.0
    )
    depth = grid.at_node["granular_flow__depth"]
    np.testing.assert_allclose(depth[grid.x_of_node == 2.0][1:-1], COS30, rtol=1e-14)
    assert volume == pytest.approx(3 * COS30, rel=1e-14)
    kwargs = dict(rheology="hydraulic", basal_friction_angle=20.0, reference_slope=30.0)
    assert volume == pytest.approx(component_volume(grid, **kwargs), rel=1e-12, abs=0)


def test_add_or_replace():
    grid = bumpy()
    first = release_from_mask(grid, grid.x_of_node < 115.0, 1.0)
    second = release_from_mask(grid, grid.y_of_node > 65.0, 0.5, add=True)
    assert first > 0.0 and second > 0.0
    assert first + second == pytest.approx(component_volume(grid), rel=1e-12)
    both = (grid.x_of_node < 115.0) & (grid.y_of_node > 65.0) & (grid.status_at_node == 0)
    np.testing.assert_allclose(grid.at_node["granular_flow__depth"][both], 1.5, rtol=1e-15)

    third = release_from_mask(grid, grid.y_of_node > 65.0, 0.5)
    assert third == pytest.approx(second, rel=1e-14)
    assert third == pytest.approx(component_volume(grid), rel=1e-12)
    assert np.all(grid.at_node["granular_flow__depth"][grid.y_of_node <= 65.0] == 0.0)


def test_only_core_nodes_are_set():
    grid = bumpy()
    grid.add_ones("granular_flow__depth", at="node")
    release_from_mask(grid, np.ones(grid.number_of_nodes, dtype=bool), 2.0)
    depth = grid.at_node["granular_flow__depth"]
    core = grid.status_at_node == NodeStatus.CORE
    assert np.all(depth[core] == 2.0) and np.all(depth[~core] == 0.0)
    assert np.all(depth[[30, 31]] == 0.0)  # closed nodes inside the grid


def test_mask_and_thickness_as_fields_or_2d_arrays():
    grid = plane_30()
    grid.add_field("release_zone", (grid.x_of_node < 5.0).astype(float))
    grid.add_field("release_thickness", 1.0 + 0.1 * grid.y_of_node)
    volume = release_from_mask(grid, "release_zone", "release_thickness")
    zone = (grid.x_of_node < 5.0) & (grid.status_at_node == 0)
    expected = np.sum(1.0 + 0.1 * grid.y_of_node[zone]) / COS30 * 4.0
    assert volume == pytest.approx(expected, rel=1e-13)
    again = release_from_mask(grid, (grid.x_of_node < 5.0).reshape(grid.shape), 1.0)
    assert again == pytest.approx(np.count_nonzero(zone) / COS30 * 4.0, rel=1e-13)


def test_bad_inputs_are_named():
    grid = plane_30()
    with pytest.raises(ValueError, match="thickness_is must be one of"):
        release_from_mask(grid, grid.x_of_node < 5.0, 1.0, thickness_is="normal")
    with pytest.raises(ValueError, match=r"thickness must be finite and >= 0 m .*node 10"):
        place_release(grid, np.where(np.arange(grid.number_of_nodes) == 10, -1.0, 1.0))
    with pytest.raises(ValueError, match=r"mask must be .* shape \(63,\) or \(7, 9\)"):
        release_from_mask(grid, np.ones((9, 7), dtype=bool), 1.0)
    with pytest.raises(ValueError, match="no at-node field 'soil'"):
        release_from_mask(grid, grid.x_of_node < 5.0, "soil")
    with pytest.raises(ValueError, match="reference_slope must be an angle"):
        place_release(grid, 1.0, reference_slope=90.0)


# -- rasters -------------------------------------------------------------------


def test_thickness_raster_file_with_nodata(tmp_path):
    grid = plane_30(shape=(6, 8))
    thickness = grid.add_zeros("thickness", at="node")
    thickness[:] = np.where(grid.x_of_node < 7.0, 1.5, -9999.0)
    (tmp_path / "thickness.asc").write_text(
        esri_ascii.dump(grid, name="thickness", nodata_value=-9999)
    )
    volume = release_from_raster(grid, tmp_path / "thickness.asc", thickness_is="vertical")
    zone = (grid.x_of_node < 7.0) & (grid.status_at_node == NodeStatus.CORE)
    assert volume == pytest.approx(np.count_nonzero(zone) * 1.5 * 4.0, rel=1e-13)
    depth = grid.at_node["granular_flow__depth"]
    np.testing.assert_allclose(depth[zone], 1.5 * COS30, rtol=1e-14)
    assert np.all(depth[~zone] == 0.0)
    assert volume == pytest.approx(component_volume(grid), rel=1e-12)


def test_thickness_geotiff_on_a_geotiff_dem(tmp_path):
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import Affine

    z = np.add.outer(np.arange(6.0)[::-1], 0.5 * np.arange(8.0)) * 10.0  # top row first
    h = np.zeros_like(z)
    h[2:4, 3:6] = 2.0  # rows 2-3 from the north = rows 2-3 from the south on 6 rows
    h[1, 1] = 5.0  # row 4 from the south
    transform = Affine(5.0, 0.0, 2.6e6, 0.0, -5.0, 1.2e6)
    profile = dict(driver="GTiff", height=6, width=8, count=1, dtype="float64",
                   crs="EPSG:2056", transform=transform)  # fmt: skip
    for name, values in (("dem.tif", z), ("h.tif", h)):
        with rasterio.open(tmp_path / name, "w", **profile) as dst:
            dst.write(values, 1)
    grid = read_dem(tmp_path / "dem.tif")
    volume = release_from_raster(grid, tmp_path / "h.tif")
    depth = grid.at_node["granular_flow__depth"].reshape(grid.shape)
    assert depth[4, 1] == 5.0 and np.count_nonzero(depth) == 7
    assert volume == pytest.approx(component_volume(grid), rel=1e-12)
    cosine = slope_cosine(grid)
    assert volume == pytest.approx(np.sum(depth.ravel() / cosine) * 25.0, rel=1e-12)


def test_mismatched_raster_is_refused(tmp_path):
    grid = plane_30()
    other = Raster(np.ones(grid.shape), (1.0, 0.0), (2.0, 2.0))
    with pytest.raises(ValueError, match="thickness raster does not match the grid: lower-left"):
        release_from_raster(grid, other)
    with pytest.raises(ValueError, match="thickness raster must be .* shape"):
        release_from_raster(grid, np.ones((3, 3)))
    coarse = RasterModelGrid((7, 9), xy_spacing=4.0)
    coarse.add_ones("thickness", at="node")
    (tmp_path / "coarse.asc").write_text(esri_ascii.dump(coarse, name="thickness"))
    with pytest.raises(ValueError, match=r"coarse.asc' does not match the grid: spacing"):
        release_from_raster(grid, tmp_path / "coarse.asc")


def test_raster_array_in_landlab_order():
    grid = plane_30()
    h = np.full(grid.shape, np.nan)
    h[1, 1:3] = 1.0  # row 1 is the southern core row
    release_from_raster(grid, h)
    depth = grid.at_node["granular_flow__depth"]
    assert set(np.flatnonzero(depth)) == {grid.nodes[1, 1], grid.nodes[1, 2]}


# -- polygons ------------------------------------------------------------------


def circle(radius, centre, n=720, clockwise=False):
    angles = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    if clockwise:
        angles = angles[::-1]
    return np.column_stack(
        (centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles))
    )


def test_annulus_area_within_one_cell_row():
    dx = 1.0
    grid = RasterModelGrid((81, 81), xy_spacing=dx)
    grid.add_zeros("topographic__elevation", at="node")
    centre, outer, inner = (40.3, 39.8), 30.0, 12.0
    volume = release_from_polygon(
        grid, circle(outer, centre), 1.0, holes=[circle(inner, centre, clockwise=True)]
    )
    area = np.pi * (outer**2 - inner**2)
    perimeter = 2.0 * np.pi * (outer + inner)
    assert abs(volume - area) <= perimeter * dx  # 1 m thick: volume = released area
    assert abs(volume - area) / area < 0.01
    depth = grid.at_node["granular_flow__depth"]
    r = np.hypot(grid.x_of_node - centre[0], grid.y_of_node - centre[1])
    assert np.all(depth[r < inner - 0.01] == 0.0)  # the hole is empty
    assert np.all(depth[(r > inner + 0.01) & (r < outer - 0.01)] == 1.0)
    assert np.all(depth[r > outer + 0.01] == 0.0)


def square(x0, y0, size):
    return [(x0, y0), (x0 + size, y0), (x0 + size, y0 + size), (x0, y0 + size), (x0, y0)]


def test_geojson_multipolygon_with_a_hole(tmp_path):
    grid = RasterModelGrid((20, 20))
    grid.add_zeros("topographic__elevation", at="node")
    # Edges on half-integers: no node on an edge, so counts are exact.
    with_hole = [square(0.5, 0.5, 8.0), square(2.5, 2.5, 3.0)[::-1]]  # 64 - 9 nodes
    plain = [square(10.5, 10.5, 4.0)]  # 16 nodes
    collection = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"name": "release"},
                "geometry": {"type": "MultiPolygon", "coordinates": [with_hole, plain]},
            }
        ],
    }
    (tmp_path / "release.geojson").write_text(json.dumps(collection))
    volume = release_from_polygon(grid, tmp_path / "release.geojson", 2.0)
    assert volume == pytest.approx(2.0 * (64 - 9 + 16), rel=1e-14)
    assert grid.at_node["granular_flow__depth"][grid.nodes[4, 4]] == 0.0  # in the hole
    inside = nodes_in_polygon(grid, collection["features"][0]["geometry"])
    assert np.count_nonzero(inside) == 64 - 9 + 16


def test_shapefile_with_a_hole(tmp_path):
    grid = RasterModelGrid((20, 20), xy_spacing=2.0, xy_of_lower_left=(1000.0, 2000.0))
    grid.add_zeros("topographic__elevation", at="node")
    outer = [
        (1001.0, 2001.0),
        (1001.0, 2021.0),
        (1021.0, 2021.0),
        (1021.0, 2001.0),
        (1001.0, 2001.0),
    ]
    hole = [
        (1005.0, 2005.0),
        (1013.0, 2005.0),
        (1013.0, 2013.0),
        (1005.0, 2013.0),
        (1005.0, 2005.0),
    ]
    files = {part: open(tmp_path / f"release.{part}", "wb") for part in ("shp", "shx", "dbf")}
    # File objects: pyshp 3.1 leaves a file open when it is given a path to write.
    with shapefile.Writer(**files, shapeType=shapefile.POLYGON) as shp:
        shp.field("name", "C")
        shp.poly([outer, hole])  # outer ring clockwise, hole counter-clockwise
        shp.record("scar")
    for stream in files.values():
        stream.close()
    volume = release_from_polygon(grid, tmp_path / "release.shp", 1.0)
    # Nodes at 1002, 1004, ..., 1020 in x and y: 10 x 10 in the ring, 4 x 4 in the hole.
    assert volume == pytest.approx((100 - 16) * 4.0, rel=1e-14)


def test_polygon_errors(tmp_path):
    grid = plane_30()
    with pytest.raises(ValueError, match="contains no core node .* coordinate reference system"):
        release_from_polygon(grid, square(500.0, 500.0, 10.0), 1.0)
    with pytest.raises(ValueError, match="GeoJSON Polygon or MultiPolygon"):
        release_from_polygon(grid, {"type": "Point", "coordinates": [1.0, 1.0]}, 1.0)
    with pytest.raises(ValueError, match="at least 3 .x, y. vertices"):
        release_from_polygon(grid, [(0.0, 0.0), (1.0, 1.0)], 1.0)
    (tmp_path / "area.kml").write_text("<kml/>")
    with pytest.raises(ValueError, match="GeoJSON .* or a shapefile"):
        release_from_polygon(grid, tmp_path / "area.kml", 1.0)


def scars(*thicknesses, crs=None):
    """A FeatureCollection of 4 x 4-node squares side by side, each with its ``thickness``."""
    features = [
        {
            "type": "Feature",
            "properties": {"name": f"scar {k}", "thickness": h},
            "geometry": {"type": "Polygon", "coordinates": [square(0.5 + 5.0 * k, 0.5, 4.0)]},
        }
        for k, h in enumerate(thicknesses)
    ]
    collection = {"type": "FeatureCollection", "features": features}
    if crs is not None:
        collection["crs"] = {"type": "name", "properties": {"name": crs}}
    return collection


def flat_grid(crs=None):
    grid = RasterModelGrid((8, 12))
    grid.add_zeros("topographic__elevation", at="node")
    set_crs(grid, crs)
    return grid


def test_thickness_from_each_polygons_attribute(tmp_path):
    grid = flat_grid("EPSG:2056")
    path = tmp_path / "scars.geojson"
    path.write_text(json.dumps(scars(1.5, 0.25, crs="urn:ogc:def:crs:EPSG::2056")))
    volume = release_from_polygon(grid, path, thickness_attribute="thickness")
    assert volume == pytest.approx(16 * 1.5 + 16 * 0.25, rel=1e-14)  # 1 m2 cells
    depth = grid.at_node["granular_flow__depth"].reshape(grid.shape)
    assert depth[1:5, 1:5].tolist() == [[1.5] * 4] * 4
    assert depth[1:5, 6:10].tolist() == [[0.25] * 4] * 4
    assert np.count_nonzero(depth) == 32


def test_thickness_attribute_of_a_shapefile(tmp_path):
    grid = flat_grid()
    files = {part: open(tmp_path / f"scars.{part}", "wb") for part in ("shp", "shx", "dbf")}
    with shapefile.Writer(**files, shapeType=shapefile.POLYGON) as shp:
        shp.field("thick_m", "N", decimal=2)
        for feature in scars(2.0, 0.5)["features"]:
            shp.poly([feature["geometry"]["coordinates"][0][::-1]])  # outer rings clockwise
            shp.record(feature["properties"]["thickness"])
    for stream in files.values():
        stream.close()
    volume = release_from_polygon(grid, tmp_path / "scars.shp", thickness_attribute="thick_m")
    assert volume == pytest.approx(16 * 2.0 + 16 * 0.5, rel=1e-14)


@pytest.mark.parametrize(
    "collection, message",
    [
        (scars(1.0, "2 m"), "polygon 1 has thickness = '2 m'; it must be a thickness in m"),
        (scars(1.0, -1.0), "polygon 1 has thickness = -1.0; it must be a thickness in m"),
        (scars(1.0, None), "polygon 1 has thickness = None"),
        ({**scars(1.0), "features": scars(1.0)["features"] * 2},
         "polygon 1 overlaps an earlier polygon at 16 node"),
    ],
)  # fmt: skip
def test_bad_thickness_attributes_are_named(collection, message):
    with pytest.raises(ValueError, match=message):
        release_from_polygon(flat_grid(), collection, thickness_attribute="thickness")


def test_thickness_attribute_errors():
    grid = flat_grid()
    with pytest.raises(ValueError, match=r"polygon 0 has no attribute 'h' \(its attributes: "):
        release_from_polygon(grid, scars(1.0), thickness_attribute="h")
    with pytest.raises(ValueError, match="needs either a thickness or a thickness_attribute"):
        release_from_polygon(grid, scars(1.0), 1.0, thickness_attribute="thickness")
    with pytest.raises(ValueError, match="needs either a thickness or a thickness_attribute"):
        release_from_polygon(grid, scars(1.0))
    with pytest.raises(ValueError, match="needs polygons with attributes"):
        release_from_polygon(grid, square(0.5, 0.5, 4.0), thickness_attribute="thickness")


@pytest.mark.parametrize("crs", ["EPSG:21781", "EPSG:4326"])
def test_a_polygon_in_another_crs_is_reprojected_onto_the_same_nodes(crs):
    # A 10 m grid in Swiss LV95 and a release polygon given in LV03 and in WGS 84.
    grid = RasterModelGrid((30, 40), xy_spacing=10.0, xy_of_lower_left=(2.6e6, 1.2e6))
    grid.add_zeros("topographic__elevation", at="node")
    set_crs(grid, "EPSG:2056")
    ring = [(2600052.0, 1200048.0), (2600247.0, 1200061.0), (2600231.0, 1200233.0),
            (2600066.0, 1200219.0), (2600052.0, 1200048.0)]  # fmt: skip
    polygon = {"type": "Polygon", "coordinates": [ring]}
    expected = nodes_in_polygon(grid, polygon)
    to_other = pyproj.Transformer.from_crs("EPSG:2056", crs, always_xy=True).transform
    other = {"type": "Polygon", "coordinates": [[list(to_other(x, y)) for x, y in ring]],
             "crs": {"type": "name", "properties": {"name": crs}}}  # fmt: skip
    with pytest.warns(UserWarning, match=f"is in the CRS {crs}, the DEM in EPSG:2056: "
                                         "reprojected to the DEM's CRS"):  # fmt: skip
        volume = release_from_polygon(grid, other, 1.0)
    inside = grid.at_node["granular_flow__depth"] > 0.0
    assert volume == pytest.approx(100.0 * np.count_nonzero(inside), rel=1e-12)
    # The vertices come back within a centimetre: the same nodes.
    assert np.array_equal(inside, expected) and np.count_nonzero(inside) > 300
    # A CRS on one side only is taken to be the other's.
    assert release_from_polygon(flat_grid(), scars(1.0, crs="EPSG:2056"), 1.0) == 16.0
    assert release_from_polygon(flat_grid("EPSG:2056"), scars(1.0), 1.0) == 16.0


def test_a_shapefile_whose_prj_is_the_esri_wkt_of_the_dems_crs_is_accepted(tmp_path):
    # AvaFrame's avaAlr: a DEM in EPSG:31287, the release's .prj the ESRI WKT of the
    # same system, whose datum ESRI names "D_MGI" where EPSG says "MGI".
    esri = pyproj.CRS.from_epsg(31287).to_wkt("WKT1_ESRI")
    assert esri.startswith('PROJCS["MGI_Austria_Lambert",GEOGCS["GCS_MGI",DATUM["D_MGI"')
    assert pyproj.CRS.from_wkt(esri) != pyproj.CRS.from_epsg(31287)  # pyproj's own test
    path = tmp_path / "rel.shp"
    with shapefile.Writer(str(path), shapeType=shapefile.POLYGON) as shapes:
        shapes.field("thickness", "N", decimal=3)
        shapes.poly([square(0.5, 0.5, 4.0)])
        shapes.record(1.0)
    path.with_suffix(".prj").write_text(esri)
    grid = flat_grid("EPSG:31287")
    assert release_from_polygon(grid, path, thickness_attribute="thickness") == 16.0
    # A CRS that moves positions by a centimetre is another CRS: reprojected.
    moved = ("+proj=lcc +lat_0=47.5 +lon_0=13.3333333333333 +lat_1=49 +lat_2=46 "
             "+x_0=400000.01 +y_0=400000 +ellps=bessel +units=m +no_defs +type=crs")  # fmt: skip
    path.with_suffix(".prj").write_text(pyproj.CRS.from_proj4(moved).to_wkt())
    with pytest.warns(UserWarning, match="reprojected to the DEM's CRS"):
        volume = release_from_polygon(grid, path, thickness_attribute="thickness", add=False)
    assert volume == 16.0


# -- LandslideProbability ------------------------------------------------------


def landslide_grid():
    """A steep (40 degree) upper slope above a gentle (5 degree) lower one, with soil inputs."""
    grid = RasterModelGrid((6, 10), xy_spacing=5.0)
    x = grid.x_of_node
    steep, gentle = np.tan(np.radians(40.0)), np.tan(np.radians(5.0))
    z = np.where(x < 20.0, steep * (20.0 - x), 0.0) + gentle * (45.0 - x)
    grid.add_field("topographic__elevation", z)
    n = grid.number_of_nodes
    grid.add_field("topographic__slope", np.where(x < 20.0, steep + gentle, gentle))
    grid.add_full("topographic__specific_contributing_area", 30.0, at="node")
    grid.add_full("soil__transmissivity", 10.0, at="node")
    grid.add_full("soil__saturated_hydraulic_conductivity", 5.0, at="node")
    grid.add_full("soil__mode_total_cohesion", 10.0, at="node")
    grid.add_full("soil__minimum_total_cohesion", 5.0, at="node")
    grid.add_full("soil__maximum_total_cohesion", 15.0, at="node")
    grid.add_full("soil__internal_friction_angle", 30.0, at="node")
    grid.add_full("soil__density", 2000.0, at="node")
    grid.add_field("soil__thickness", 1.0 + 0.01 * np.arange(n))
    return grid


def test_release_from_landslide_probability():
    grid = landslide_grid()
    LandslideProbability(grid, number_of_iterations=50, seed=7).calculate_landslide_probability()
    probability = grid.at_node["landslide__probability_of_failure"]
    core = grid.status_at_node == NodeStatus.CORE
    steep = core & (grid.x_of_node < 15.0)  # nodes on the 40 degree part
    assert np.all(probability[steep] == 1.0)
    assert np.all(probability[core & (grid.x_of_node > 25.0)] == 0.0)

    volume = release_from_landslide_probability(grid, threshold=0.5)
    failed = core & (probability >= 0.5)
    depth = grid.at_node["granular_flow__depth"]
    soil = grid.at_node["soil__thickness"]
    np.testing.assert_array_equal(depth[failed], soil[failed])  # bed-normal by default
    assert np.all(depth[~failed] == 0.0)
    assert volume == pytest.approx(np.sum(soil[failed] / slope_cosine(grid)[failed]) * 25.0)
    assert volume == pytest.approx(component_volume(grid), rel=1e-12)

    vertical = release_from_landslide_probability(grid, threshold=0.5, thickness_is="vertical")
    assert vertical == pytest.approx(np.sum(soil[failed]) * 25.0, rel=1e-12)


def test_landslide_probability_errors_and_empty_release():
    grid = landslide_grid()
    with pytest.raises(ValueError, match="calculate_landslide_probability"):
        release_from_landslide_probability(grid)
    grid.add_zeros("landslide__probability_of_failure", at="node")
    with pytest.raises(ValueError, match=r"threshold must be a probability in \(0, 1\]"):
        release_from_landslide_probability(grid, threshold=0.0)
    assert release_from_landslide_probability(grid, threshold=0.1) == 0.0
    assert np.all(grid.at_node["granular_flow__depth"] == 0.0)


def test_the_run_summary_says_which_input_was_reprojected(tmp_path, recwarn):
    grid = RasterModelGrid((20, 30), xy_spacing=10.0, xy_of_lower_left=(2.6e6, 1.2e6))
    grid.add_field("topographic__elevation", -0.5 * (grid.x_of_node - 2.6e6), at="node")
    (tmp_path / "dem.asc").write_text(esri_ascii.dump(grid, name="topographic__elevation"))
    (tmp_path / "dem.prj").write_text("EPSG:2056")
    to_lv03 = pyproj.Transformer.from_crs("EPSG:2056", "EPSG:21781", always_xy=True).transform
    ring = [to_lv03(x, y) for x, y in square(2600045.0, 1200045.0, 60.0)]  # edges between nodes
    (tmp_path / "release.geojson").write_text(json.dumps({
        "type": "Polygon", "coordinates": [ring],
        "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::21781"}}}))
    (tmp_path / "run.toml").write_text(
        '[dem]\npath = "dem.asc"\n[release]\npolygon = "release.geojson"\nthickness = 1.0\n'
        '[model]\nbasal_friction_angle = 30.0\n[run]\nduration = 0.5\n'
    )
    summary = runner.run(tmp_path / "run.toml")
    assert summary["released"] == pytest.approx(6 * 6 * 100.0 / np.cos(np.arctan(0.5)), rel=1e-12)
    assert summary["reprojected"] == [
        "the release polygon "
        f"'{tmp_path / 'release.geojson'}' is in the CRS EPSG:21781, the DEM in EPSG:2056: "
        "reprojected to the DEM's CRS"
    ]
    assert summary["reprojected"][0] in runner.format_summary(summary)
    assert not [w for w in recwarn if issubclass(w.category, ReprojectedWarning)]
