<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <!-- RAFSourceProxy (vtkSMRAFSourceProxy) is a SourceProxy that picks the transfer
         functions from ParaView's colour maps (TransferFunctionMode). -->
    <RAFSourceProxy name="RayAttenuation"
                 class="vtkRayAttenuationFunction"
                 label="Ray Attenuation Function">
      <Documentation
        short_help="Ray attenuation function (per-pixel, per-bin histogram of light) of a volume."
        long_help="Computes, for every pixel of a W x H camera image, how much of the pixel's light the samples of each of N scalar bins contributed (F), and the transmittance left (T). Stored instead of the volume, it lets the image be recoloured later. The ground-truth mode renders premultiplied DVR with the same sampler.">
        Samples every ray at t = m dt from its origin, trilinearly interpolates the chosen
        point scalar, corrects the opacity for dt and the unit distance, and accumulates
        alpha T per bin, front to back. Output: a 2D image with point arrays attenuation
        (N components) and transmittance, plus depth_moment and optical_depth when asked.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type" composite_data_supported="1">
          <DataType value="vtkDataSet"/>
          <DataType value="vtkCompositeDataSet"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any"/>
        <Documentation>Image data with a point scalar array (any decomposition, also several image blocks per process), or any dataset it can resample to image data first (unstructured, rectilinear and structured grids, polydata, AMR, multiblock: see Sampling Dimensions).</Documentation>
      </InputProperty>

      <StringVectorProperty name="SelectInputScalars"
                            label="Scalars"
                            command="SetInputArrayToProcess"
                            number_of_elements="5"
                            element_types="0 0 0 0 2"
                            animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The point array whose values are binned and mapped to opacity. Its colour map in the Color Map Editor is the one the filter uses (TransferFunctionMode).</Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="Component" command="SetComponent"
                         number_of_elements="1" default_values="0">
        <NumberOfComponentsDomain name="comps" enable_magnitude="1">
          <RequiredProperties>
            <Property function="Input" name="Input"/>
            <Property function="ArraySelection" name="SelectInputScalars"/>
          </RequiredProperties>
        </NumberOfComponentsDomain>
        <Documentation>The component of a multi-component array to bin (X, Y, Z, ...), or its Magnitude (the value equal to the number of components, as in ParaView's own filters; -1 also means the magnitude).</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="OutputMode" command="SetOutputMode"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Ray attenuation function"/>
          <Entry value="1" text="Ground-truth DVR"/>
        </EnumerationDomain>
        <Documentation>RAF (attenuation per bin + transmittance) or ground-truth DVR (premultiplied rgb + transmittance) with the same sampler.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="NumberOfBins" command="SetNumberOfBins"
                         number_of_elements="1" default_values="16">
        <IntRangeDomain name="range" min="1" max="256"/>
        <Documentation>Number of uniform scalar bins N (1..256).</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="UseCustomRange" command="SetUseCustomRange"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Use the ScalarRange below instead of the global range of the array.</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="ScalarRange" command="SetScalarRange"
                            number_of_elements="2" default_values="0 1">
        <ArrayRangeDomain name="range">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
            <Property name="SelectInputScalars" function="ArraySelection"/>
          </RequiredProperties>
        </ArrayRangeDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="UseCustomRange" value="1"/>
        </Hints>
        <Documentation>Bin range [s0, s1] with s0 &lt; s1, used when UseCustomRange is on.</Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="ImageSize" command="SetImageSize"
                         number_of_elements="2" default_values="512 512">
        <IntRangeDomain name="range" min="1 1" max="16384 16384"/>
        <Documentation>Output image width and height in pixels.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="CameraMode" command="SetCameraMode"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Default view of the data"/>
          <Entry value="1" text="Explicit camera"/>
        </EnumerationDomain>
        <Documentation>Default view: ParaView's reset camera, then Azimuth, Elevation, Zoom. Explicit: the camera fields below.</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Azimuth" command="SetAzimuth"
                            number_of_elements="1" default_values="0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="CameraMode" value="0"/>
        </Hints>
        <Documentation>Default view: degrees about the view up through the focal point, after ParaView's reset camera.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Elevation" command="SetElevation"
                            number_of_elements="1" default_values="0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="CameraMode" value="0"/>
        </Hints>
        <Documentation>Default view: degrees about the right vector through the focal point (view up re-orthogonalised).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Zoom" command="SetZoom"
                            number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="0.001"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="CameraMode" value="0"/>
        </Hints>
        <Documentation>Default view: distance and parallel scale divided by this factor (&gt; 0).</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Position" command="SetPosition"
                            number_of_elements="3" default_values="0 0 1">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="CameraMode" value="1"/>
        </Hints>
        <Documentation>Explicit camera: the eye position in world coordinates.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FocalPoint" command="SetFocalPoint"
                            number_of_elements="3" default_values="0 0 0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="CameraMode" value="1"/>
        </Hints>
        <Documentation>Explicit camera: the point looked at.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ViewUp" command="SetViewUp"
                            number_of_elements="3" default_values="0 1 0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="CameraMode" value="1"/>
        </Hints>
        <Documentation>Explicit camera: the view up vector (not parallel to the view direction).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ViewAngle" command="SetViewAngle"
                            number_of_elements="1" default_values="30">
        <DoubleRangeDomain name="range" min="0.01" max="179"/>
        <Documentation>Perspective view angle in degrees (0 &lt; angle &lt; 180), as VTK's camera.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="ParallelProjection" command="SetParallelProjection"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Parallel (orthographic) projection instead of perspective.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="ParallelScale" command="SetParallelScale"
                            number_of_elements="1" default_values="1">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="CameraMode" value="1"/>
        </Hints>
        <Documentation>Half the image height in world units (parallel projection).</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SampleDistance" command="SetSampleDistance"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Distance dt between samples in world units; 0 = half the smallest grid spacing.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="OpacityUnitDistance" command="SetOpacityUnitDistance"
                            number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Unit distance u of the opacity correction alpha = 1 - (1 - a)^(dt/u).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaximumSamplesPerRay" command="SetMaximumSamplesPerRay"
                            number_of_elements="1" default_values="1e6"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1"/>
        <Documentation>Requests whose rays could take more samples than this (the volume's diagonal over the sample distance) fail before any sampling, instead of running for hours.</Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="TransferFunctionMode"
                         label="Transfer Function Mode"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Color Map Editor"/>
          <Entry value="1" text="Preset"/>
          <Entry value="2" text="Explicit"/>
        </EnumerationDomain>
        <Documentation>Where the opacity (and, for Ground-truth DVR, the colour) transfer functions come from. Color Map Editor: the colour map and opacity function ParaView keeps for the Scalars array, the ones the Color Map Editor edits when a view is coloured by that array (a colour map never scaled to data is first rescaled to the bin range); editing them re-runs the filter. Preset: the ParaView preset named below, rescaled to the bin range by default. Explicit: the ColorFunction and OpacityFunction properties as set from Python (setting either selects this mode); without them, a linear opacity ramp over the bin range and white.</Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="Preset"
                            number_of_elements="1" default_values="Cool to Warm">
        <StringListDomain name="list">
          <String value="Cool to Warm"/>
          <String value="Viridis (matplotlib)"/>
          <String value="Inferno (matplotlib)"/>
          <String value="Plasma (matplotlib)"/>
          <String value="Black-Body Radiation"/>
          <String value="Blue Orange (divergent)"/>
          <String value="Rainbow Desaturated"/>
          <String value="Rainbow Uniform"/>
          <String value="Turbo"/>
          <String value="Jet"/>
          <String value="X Ray"/>
          <String value="Grayscale"/>
        </StringListDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TransferFunctionMode" value="1"/>
        </Hints>
        <Documentation>Name of a ParaView colour map preset (any name of the Color Map Editor's preset dialog works from Python). Its RGBPoints give the colours and its opacity Points, when it has any, the opacity; a preset without opacity gets a linear ramp.</Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="PresetRange"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Rescale to the bin range"/>
          <Entry value="1" text="Preset's own values"/>
        </EnumerationDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TransferFunctionMode" value="1"/>
        </Hints>
        <Documentation>Rescale the preset to the bin range (the custom range, or the data range of the array), as ParaView's preset dialog does, or keep the values the preset was written with.</Documentation>
      </IntVectorProperty>

      <ProxyProperty name="OpacityFunction" command="SetOpacityFunction" null_on_empty="1"
                     panel_visibility="never">
        <ProxyGroupDomain name="groups">
          <Group name="piecewise_functions"/>
        </ProxyGroupDomain>
        <Documentation>Opacity transfer function a(v) (a piecewise function, e.g. GetOpacityTransferFunction('RTData') in pvpython). Set by the filter in the Color Map Editor and Preset modes. Without one, a linear ramp from 0 to 1 over the bin range is used.</Documentation>
      </ProxyProperty>

      <ProxyProperty name="ColorFunction" command="SetColorFunction" null_on_empty="1"
                     panel_visibility="never">
        <ProxyGroupDomain name="groups">
          <Group name="lookup_tables"/>
        </ProxyGroupDomain>
        <Documentation>Colour transfer function of the ground-truth DVR mode (a colour map, e.g. GetColorTransferFunction('RTData') in pvpython), evaluated as VTK does in its colour space. Set by the filter in the Color Map Editor and Preset modes. Without one, white.</Documentation>
      </ProxyProperty>

      <IntVectorProperty name="PerBinColors" command="SetPerBinColors"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>DVR mode: colour each sample with the colour at its bin centre (equals RAF reconstruction exactly).</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ComputeDepthMoment" command="SetComputeDepthMoment"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Also output depth_moment D(k) = sum alpha T t per bin.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ComputeOpticalDepth" command="SetComputeOpticalDepth"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Also output optical_depth Tau(k) = sum -ln(1 - alpha) per bin.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ComputeOpticalDepthMoments" command="SetComputeOpticalDepthMoments"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Also output the optical-depth moments optical_depth_moment1 = sum tau w and optical_depth_moment2 = sum tau w^2 per bin (tau = -ln(1 - alpha), w the sample's view depth minus the field data raf_moment_origin, the nearest view depth of the volume's box), for the whole ray and every depth layer; implies optical_depth. With depth layers they let method "layered" model where each bin's opacity lies in each interval.</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="DepthLayers" command="SetDepthLayers"
                         label="Depth Layers"
                         number_of_elements="1" default_values="1">
        <IntRangeDomain name="range" min="1" max="64"/>
        <Documentation>RAF mode: also output the interval RAF of each of L depth intervals of every pixel's ray, closed at equal steps of log(1 + its accumulated optical depth) (arrays layer_NN_attenuation, layer_NN_transmittance and the chosen channels, NN = 00 at the front; the fractions 0, 1/L, ..., 1 in the field data raf_layer_boundaries). Composed front to back they give the plain RAF; opacity changes are reconstructed far more exactly from them (method "layered"). 1 = no layers.</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="BinOpacityScales"
                            label="Bin Opacity Scales"
                            command="AddBinOpacityScale"
                            clean_command="ClearBinOpacityScales"
                            repeat_command="1"
                            number_of_elements_per_command="1"
                            use_index="0"
                            number_of_elements="0"
                            panel_visibility="advanced">
        <Documentation>Opacity modulation: one factor s_k &gt;= 0 per bin scales the optical depth of that bin's samples (alpha' = 1 - (1 - alpha)^s_k). Empty: none.</Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="CompositeStrategy" command="SetCompositeStrategy"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="2-3 swap"/>
          <Entry value="1" text="Direct send"/>
          <Entry value="2" text="Gather"/>
        </EnumerationDomain>
        <Documentation>How the processes' interval attenuation functions are composited: 2-3 swap (Yu, Wang, Ma SC08), direct send, or gather to process 0. All give the same image.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="BoundaryExchange" command="SetBoundaryExchange"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic"/>
          <Entry value="1" text="Off"/>
          <Entry value="2" text="On"/>
        </EnumerationDomain>
        <Documentation>Exchange the missing layer of points between pieces that do not share their boundary points (automatic: when the pieces tile the volume without sharing).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SynchronousSends" command="SetSynchronousSends"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Use synchronous sends (MPI_Issend) in every exchange: slower; shows the exchange free of deadlocks.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="PiecesAsGiven" command="SetPiecesAsGiven"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Take the image pieces as the producer holds them (Catalyst: a simulation's blocks) instead of asking for piece rank of size: nothing is cropped, any decomposition is used as given.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LayoutAgreed" command="SetLayoutAgreed"
                         number_of_elements="1" default_values="0" panel_visibility="never">
        <BooleanDomain name="bool"/>
        <Documentation>Set by the in-situ adaptor only, which has checked every process's block before the step: each process's input is one image piece of the pipeline's whole extent, and the filter skips its own collective checks of the inputs.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SamplingDimensions" command="SetSamplingDimensions"
                         number_of_elements="3" default_values="0 0 0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0 0 0"/>
        <Documentation>Input that is not image data is resampled to image data first (vtkPResampleToImage over its bounds) with this many points per axis; 0 chooses about as many points as the input has.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LastSamplingDimensions" command="GetLastSamplingDimensions"
                         number_of_elements="3" default_values="0 0 0" information_only="1">
        <SimpleIntInformationHelper/>
        <Documentation>Points per axis of the image the last update resampled a non-image input to (0 0 0: the input was image data, used as it is).</Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0"/>
        <Documentation>Threads for the ray loop; 0 = all the machine offers.</Documentation>
      </IntVectorProperty>

      <Hints>
        <ShowInMenu category="Ray Attenuation"/>
      </Hints>
    </RAFSourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
