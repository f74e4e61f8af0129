"""Two CRSs are the same as GIS software takes them: by definition, EPSG code or positions."""

import pyproj
import pytest

from landlab_granularflow.io.georeference import same_crs
from landlab_granularflow.io.vector import crs_of
from landlab_granularflow.io.vector import in_crs

#: EPSG:2056 (Swiss LV95) as a PROJ string: no EPSG code, and no datum shift.
LV95_PROJ = ("+proj=somerc +lat_0=46.9524055555556 +lon_0=7.43958333333333 +k_0=1 "
             "+x_0=2600000 +y_0=1200000 +ellps=bessel +units=m +no_defs +type=crs")  # fmt: skip
#: A 10 km square in LV95.
BERN = (2.6e6, 1.2e6, 2.61e6, 1.21e6)


def test_the_esri_wkt_of_an_epsg_crs_is_that_crs():
    esri = pyproj.CRS.from_epsg(31287).to_wkt("WKT1_ESRI")
    assert pyproj.CRS.from_wkt(esri) != pyproj.CRS.from_epsg(31287)
    assert same_crs(esri, "EPSG:31287") and same_crs("EPSG:31287", esri)


def test_a_crs_that_moves_no_position_over_the_extent_is_the_same():
    assert pyproj.CRS.from_user_input(LV95_PROJ).to_epsg(min_confidence=90) is None
    assert not same_crs(LV95_PROJ, "EPSG:2056")  # without an extent: not known
    assert same_crs(LV95_PROJ, "EPSG:2056", extent=BERN)
    moved = LV95_PROJ.replace("+x_0=2600000", "+x_0=2600000.01")  # a centimetre east
    assert not same_crs(moved, "EPSG:2056", extent=BERN)


def test_other_crss_stay_other():
    assert not same_crs("EPSG:2056", "EPSG:21781", extent=BERN)  # LV95 and LV03
    assert not same_crs("EPSG:4326", "EPSG:2056", extent=(7.0, 46.0, 8.0, 47.0))


def test_a_polygon_in_the_esri_wkt_of_the_target_crs_is_left_as_it_is():
    esri = pyproj.CRS.from_epsg(31287).to_wkt("WKT1_ESRI")
    square = [[4.0e5, 4.0e5], [4.1e5, 4.0e5], [4.1e5, 4.1e5], [4.0e5, 4.0e5]]
    polygon = {"type": "Polygon", "coordinates": [square],
               "crs": {"type": "name", "properties": {"name": esri}}}  # fmt: skip
    assert in_crs(polygon, "EPSG:31287") is polygon
    with pytest.warns(UserWarning, match="the polygon is in the CRS 'MGI_Austria_Lambert', "
                                         "the DEM in EPSG:4326: reprojected"):  # fmt: skip
        degrees = in_crs(polygon, "EPSG:4326")
    assert crs_of(degrees) == "EPSG:4326"
    assert 13.0 < degrees["coordinates"][0][0][0] < 14.0  # longitude near 13.33 E
