<ServerManagerConfiguration>
  <ProxyGroup name="representations">
    <!-- ParaView's UnstructuredGridVolumeRepresentation (same properties,
         same sub-mappers, same SI class) with the VTK class swapped for one
         that always draws with vtkCellProjectionMapper. -->
    <RepresentationProxy name="CellProjectionVolumeRepresentation"
                         class="vtkCellProjectionVolumeRepresentation"
                         processes="client|renderserver|dataserver"
                         base_proxygroup="representations"
                         base_proxyname="UnstructuredGridVolumeRepresentation">
      <Documentation short_help="Volume rendering with vtkCellProjectionMapper.">
        Renders an unstructured grid (tetrahedralized on the fly) by
        projecting and integrating its cells with vtkCellProjectionMapper.
        Colour, opacity, unit distance and the scalar array are shared with
        the Volume representation; Shade with Ambient, Diffuse, Specular and
        SpecularPower light it as on ParaView's image Volume representation.
      </Documentation>

      <IntVectorProperty name="Backend"
                         command="SetBackend"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Auto" />
          <Entry value="1" text="Serial" />
          <Entry value="2" text="OpenMP" />
          <Entry value="3" text="CUDA" />
        </EnumerationDomain>
        <Documentation>
          Where cells are integrated. Auto picks CUDA when available, then
          OpenMP, then serial.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="Integration"
                         command="SetIntegration"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Exact" />
          <Entry value="1" text="Sampled" />
        </EnumerationDomain>
        <Documentation>
          Exact: closed-form integration of the linear transfer function
          segments through each cell. Sampled: NumberOfSamples midpoint
          samples per cell.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="NumberOfSamples"
                         command="SetNumberOfSamples"
                         number_of_elements="1"
                         default_values="8">
        <IntRangeDomain name="range" min="1" max="4096" />
        <Documentation>Samples per cell for Sampled integration.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Integration"
                                   value="1" />
        </Hints>
      </IntVectorProperty>

      <IntVectorProperty name="NumberOfThreads"
                         command="SetNumberOfThreads"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="4096" />
        <Documentation>CPU threads for the OpenMP backend; 0 uses all cores.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfHashBlocks"
                         command="SetNumberOfHashBlocks"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Auto" />
          <Entry value="1" text="1" />
          <Entry value="4" text="4" />
          <Entry value="16" text="16" />
          <Entry value="64" text="64" />
        </EnumerationDomain>
        <Documentation>Hash blocks (pixel (x, y) in block (x mod S, y mod S)); Auto
        chooses from the memory budget.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MemoryBudget"
                         command="SetMemoryBudgetMiB"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1048576" />
        <Documentation>Working memory in MiB the renderer keeps to beyond the mesh;
        0 means 1 GiB on the CPU and, with CUDA, a quarter of the card's memory
        (at least 1 GiB, at most half of what is free).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ProgressiveRendering"
                         command="SetProgressiveRendering"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>During interaction render only the hash blocks that fit the
        allotted time; the still render draws them all.</Documentation>
      </IntVectorProperty>
      <!-- As ParaView's image volume representation names them, so that
           scripts and state files carry over. -->
      <IntVectorProperty name="BlendMode"
                         command="SetBlendMode"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <!-- See vtkVolumeMapper::BlendModes -->
          <Entry value="0" text="Composite" />
          <Entry value="1" text="Maximum Intensity" />
          <Entry value="2" text="Minimum Intensity" />
          <Entry value="3" text="Average Intensity" />
          <Entry value="4" text="Additive" />
          <Entry value="5" text="Isosurface" />
        </EnumerationDomain>
        <Documentation>How a ray's samples make its pixel: composited, the
        largest or smallest scalar, their average, their sum, or the
        isosurfaces at IsosurfaceValues; each exact per cell.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="IsosurfaceValues"
                            command="SetIsosurfaceValue"
                            label="Isosurfaces"
                            number_of_elements="0"
                            number_of_elements_per_command="1"
                            repeat_command="1"
                            set_number_command="SetNumberOfIsosurfaces"
                            use_index="1"
                            animateable="1">
        <ArrayRangeDomain name="scalar_range">
          <RequiredProperties>
            <Property function="Input" name="Input" />
            <Property function="ArraySelection" name="ColorArrayName" />
          </RequiredProperties>
        </ArrayRangeDomain>
        <Documentation>The values at which Isosurface blending shows
        surfaces (at most 16).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="BlendMode"
                                   value="5" />
        </Hints>
      </DoubleVectorProperty>
      <!-- Shading, named, ranged and defaulted as on ParaView's image volume
           representation (UniformGridVolumeRepresentation); the unstructured
           grid one we derive from has none of these. The Extension below
           makes Ambient, Diffuse, Specular and SpecularPower follow the
           surface representation's (as ParaView's image data
           representation does), so rep.Ambient sets both. -->
      <IntVectorProperty name="Shade"
                         command="SetShade"
                         number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Light Composite and Isosurface blending with the
        view's lights (Ambient, Diffuse, Specular, SpecularPower). The normal
        is the scalar's gradient (ShadingGradient).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ShadingGradient"
                         command="SetShadingGradient"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Smooth" />
          <Entry value="1" text="Cell" />
        </EnumerationDomain>
        <Documentation>Where Shade's normals come from. Smooth: vertex
        gradients interpolated in each tetrahedron (a grid cut into
        tetrahedra does not show its facets). Cell: each tetrahedron's own
        gradient, constant in it: the lighting is exact, and what the Volume
        representation shows of the field resampled to image
        data.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Shade"
                                   value="1" />
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="Ambient"
                            command="SetAmbient"
                            number_of_elements="1"
                            default_values="0.0">
        <DoubleRangeDomain name="range" min="0" max="1" />
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Diffuse"
                            command="SetDiffuse"
                            number_of_elements="1"
                            default_values="1.0">
        <DoubleRangeDomain name="range" min="0" max="1" />
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Specular"
                            command="SetSpecular"
                            number_of_elements="1"
                            default_values="0.0">
        <DoubleRangeDomain name="range" min="0" max="1" />
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SpecularPower"
                            command="SetSpecularPower"
                            number_of_elements="1"
                            default_values="100.0">
        <DoubleRangeDomain name="range" min="0" max="100" />
      </DoubleVectorProperty>
      <!-- Values read back from the mapper (tests, GUI "information"). -->
      <IntVectorProperty name="BackendInfo" command="GetBackend" information_only="1" />
      <IntVectorProperty name="IntegrationInfo" command="GetIntegration" information_only="1" />
      <IntVectorProperty name="NumberOfSamplesInfo" command="GetNumberOfSamples" information_only="1" />
      <IntVectorProperty name="NumberOfThreadsInfo" command="GetNumberOfThreads" information_only="1" />
      <IntVectorProperty name="NumberOfHashBlocksInfo" command="GetNumberOfHashBlocks" information_only="1" />
      <IntVectorProperty name="MemoryBudgetInfo" command="GetMemoryBudgetMiB" information_only="1" />
      <IntVectorProperty name="ProgressiveRenderingInfo" command="GetProgressiveRendering" information_only="1" />
      <IntVectorProperty name="BlendModeInfo" command="GetBlendMode" information_only="1" />
      <IntVectorProperty name="ShadingGradientInfo" command="GetShadingGradient" information_only="1" />
      <!-- From the volume property the mapper renders with. -->
      <IntVectorProperty name="ShadeInfo" command="GetShade" information_only="1" />
      <DoubleVectorProperty name="AmbientInfo" command="GetAmbient" information_only="1" />
      <DoubleVectorProperty name="DiffuseInfo" command="GetDiffuse" information_only="1" />
      <DoubleVectorProperty name="SpecularInfo" command="GetSpecular" information_only="1" />
      <DoubleVectorProperty name="SpecularPowerInfo" command="GetSpecularPower" information_only="1" />
      <!-- end of CellProjectionVolumeRepresentation -->
    </RepresentationProxy>

    <!-- Adds "Cell Projection Volume" to the Representation list of every
         unstructured grid. -->
    <Extension name="UnstructuredGridRepresentation">
      <RepresentationType subproxy="CellProjectionVolumeRepresentation"
                          text="Cell Projection Volume" />
      <SubProxy>
        <Proxy name="CellProjectionVolumeRepresentation"
               proxygroup="representations"
               proxyname="CellProjectionVolumeRepresentation" />
        <ShareProperties subproxy="VolumeRepresentation">
          <Exception name="Input" />
          <Exception name="Visibility" />
          <Exception name="SelectMapper" />
        </ShareProperties>
        <!-- The composite already exposes Ambient, Diffuse, Specular and
             SpecularPower from its surface representation (its "Lighting"
             group, which hides itself only for "Volume", so it shows for
             this representation): exposing ours too would clash, so they
             follow the surface's, as the image Volume's do. The other names
             the two have in common reach us through VolumeRepresentation
             already (it follows the surface too): the same values twice. -->
        <ShareProperties subproxy="SurfaceRepresentation">
          <Exception name="Input" />
          <Exception name="Visibility" />
        </ShareProperties>
        <ExposedProperties>
          <PropertyGroup label="Cell Projection">
            <Property name="Backend" />
            <Property name="Integration" />
            <Property name="NumberOfSamples" />
            <Property name="NumberOfThreads" />
            <Property name="NumberOfHashBlocks" />
            <Property name="MemoryBudget" />
            <Property name="ProgressiveRendering" />
            <Property name="BlendMode" />
            <Property name="IsosurfaceValues" />
            <Property name="Shade" />
            <Property name="ShadingGradient" />
            <Property name="ScalarOpacityUnitDistance"
                      exposed_name="CellProjectionUnitDistance"
                      panel_visibility="advanced" />
            <Hints>
              <PropertyWidgetDecorator type="GenericDecorator"
                                       mode="visibility"
                                       property="Representation"
                                       value="Cell Projection Volume" />
            </Hints>
          </PropertyGroup>
          <Property name="BackendInfo" />
          <Property name="IntegrationInfo" />
          <Property name="NumberOfSamplesInfo" />
          <Property name="NumberOfThreadsInfo" />
          <Property name="NumberOfHashBlocksInfo" />
          <Property name="MemoryBudgetInfo" />
          <Property name="ProgressiveRenderingInfo" />
          <Property name="BlendModeInfo" />
          <Property name="ShadingGradientInfo" />
          <Property name="ShadeInfo" />
          <Property name="AmbientInfo" />
          <Property name="DiffuseInfo" />
          <Property name="SpecularInfo" />
          <Property name="SpecularPowerInfo" />
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>
</ServerManagerConfiguration>
